// SPDX-License-Identifier: MIT
// A motion as a BVH of the SMPL skeleton, for Blender, MotionBuilder and the like: SMPL's 24 joints by
// name, offsets from the body's rest joints (metres, y up), the root with Xposition Yposition
// Zposition Zrotation Yrotation Xrotation and every other joint with Zrotation Yrotation Xrotation
// (local R = Rz Ry Rx, degrees), an End Site on each leaf. Forward kinematics of the file gives the
// SMPL joints of the motion exactly (vertices need the body model).
#pragma once
#include <array>
#include <string>
#include <vector>

#include "vmp/motion/clips.h"

namespace vmp {

const std::array<const char*, 24>& smpl_joint_names();

// rest_joints [24 * 3] (rest_joints_of(body, m.betas) for the motion's shape); parents: SMPL's tree.
// Written atomically.
void write_smpl_bvh(const std::string& path, const MotionClip& m, const std::vector<float>& rest_joints,
                    const std::vector<int32_t>& parents);

// Z, Y, X angles in degrees with R = Rz(z) Ry(y) Rx(x) for a row-major rotation matrix.
std::array<double, 3> matrix_to_euler_zyx(const float* R);

}  // namespace vmp
