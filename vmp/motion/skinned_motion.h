// SPDX-License-Identifier: MIT
// A motion as real-time renderers draw it (what the glTF export and the viewer page both hold): the
// body's mesh in the motion's rest shape with each vertex's four strongest joints (linear blend
// skinning with four influences, as glTF and three.js take it), each joint's rotation per frame as a
// quaternion, and the root's path. Also the joints posed on the host, for per-frame errors.
#pragma once
#include <cstdint>
#include <vector>

#include "vmp/body/body_model.h"
#include "vmp/io/motion_clip.h"

namespace vmp {

struct SkinnedMesh {
  std::vector<float> positions;    // [V, 3]: v_template + shapedirs . betas
  std::vector<uint8_t> joints;     // [V, 4]: the four joints with the largest weights, strongest first
  std::vector<float> weights;      // [V, 4]: their weights, renormalised to sum to 1
  std::vector<float> rest_joints;  // [24, 3]: J_regressor . positions
};
SkinnedMesh skinned_mesh(const BodyModel& body, const std::vector<float>& betas);

// [frames, 24, 4]: each joint's local rotation as a unit quaternion (x, y, z, w), kept on one
// hemisphere from frame to frame so that interpolating between frames takes the short way round.
std::vector<float> joint_quaternions(const MotionClip& m);
// [frames, 3]: where the root joint is, rest position plus the frame's translation.
std::vector<float> root_path(const MotionClip& m, const std::vector<float>& rest_joints);
// [frames, 24, 3]: the joints posed by forward kinematics (rotations about each joint, the root moved
// by the translation), where the SMPL layer puts them.
std::vector<float> posed_joints(const MotionClip& m, const std::vector<float>& rest_joints, const int32_t* parents);

}  // namespace vmp
