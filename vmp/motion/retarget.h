// SPDX-License-Identifier: MIT
// From world joint positions of another skeleton (e.g. a CMU BVH clip) to SMPL joint rotations for a
// given SMPL rest skeleton: each joint's global rotation turns its rest bone(s) onto the posed bone
// directions (the smallest turn on top of its parent for one child; the best-fitting rotation, by
// Horn's quaternion method, for the pelvis and the upper spine, which have several; the upper spine aims
// at the shoulders, past the collars, whose inner ends rigs place differently), and the root is
// translated onto the posed pelvis. Bone lengths are the SMPL skeleton's: only directions transfer.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "vmp/io/bvh.h"

namespace vmp {

struct SmplPose {
  std::vector<float> rotmats;  // [24, 9], local, row-major
  std::array<float, 3> trans{0, 0, 0};
};

// posed: [24] world positions in SMPL joint order; rest_joints: [24 * 3]; parents: SMPL's tree.
SmplPose retarget_to_smpl(const std::vector<geo::Vec>& posed, const std::vector<float>& rest_joints,
                          const std::vector<int32_t>& parents);
// (The positions of another rig's BVH frame at SMPL's joints: vmp/motion/rigs.h.)

}  // namespace vmp
