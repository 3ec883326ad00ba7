// SPDX-License-Identifier: MIT
// The SMPL layer's CPU reference (kernels/ref/smpl_ref.cpp) on a whole motion: what host-side
// exports and viewers are checked against.
#pragma once
#include <gtest/gtest.h>

#include <vector>

#include "vmp/body/body_model.h"
#include "vmp/body/synthetic_body.h"
#include "vmp/io/motion_clip.h"

namespace vmp_test {

// A suite on the synthetic body and the bundled walk (vmp/data/walk_131_01.npz) on it, made once.
class SyntheticWalkTest : public testing::Test {
 protected:
  static void SetUpTestSuite();
  static void TearDownTestSuite();
  static vmp::SyntheticBody* body_;
  static vmp::MotionClip* walk_;
};

// [frames, 24, 3]: the motion's joints, metres, translation included.
std::vector<float> reference_joints(const vmp::BodyModel& body, const vmp::MotionClip& m);

}  // namespace vmp_test
