// SPDX-License-Identifier: MIT
// The SMPL layer's CPU reference (kernels/ref/smpl_ref.cpp) on a whole motion: what host-side
// exports and viewers are checked against.
#pragma once
#include <vector>

#include "vmp/body/body_model.h"
#include "vmp/io/motion_clip.h"

namespace vmp_test {

// [frames, 24, 3]: the motion's joints, metres, translation included.
std::vector<float> reference_joints(const vmp::BodyModel& body, const vmp::MotionClip& m);

}  // namespace vmp_test
