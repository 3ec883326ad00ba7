// SPDX-License-Identifier: MIT
// Rotation conversions on the host, as the motion files and the model's features need them: 6D
// (pytorch3d/ACTOR's convention, docs/MODEL.md §2 A), axis-angle (smplx's Rodrigues) and row-major
// 3x3 matrices as float[9]. Computed in double. The device's RotationToMatrix kernel does the
// forward conversions for whole batches; its CPU reference (kernels/ref/rotation_ref.cpp) is kept
// apart from this code on purpose, and test_rotation_smpl checks the two agree.
#pragma once

namespace vmp::rot {

void rot6d_to_matrix(const float* d6, float* R);      // 6 -> 9
void matrix_to_rot6d(const float* R, float* d6);      // the first two rows
void axis_angle_to_matrix(const float* aa, float* R);  // smplx's batch_rodrigues
void matrix_to_axis_angle(const float* R, float* aa);  // angle in [0, pi]; stable near 0 and pi

}  // namespace vmp::rot
