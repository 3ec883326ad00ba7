// SPDX-License-Identifier: MIT
// The mirror average of landmark capture (vmp::capture_detail::capture_window): the landmark features of a
// frame flipped left-right, the motion mirrored back (vmp::mirror_features), and the whole window, with and
// without the mirror image, against the PyTorch reference (train_landmarks.window_in_camera) on the shipped
// lifter and its generator.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "engine/safetensors.h"
#include "tests/kernel_check.h"
#include "tests/torch_golden.h"
#include "vmp/capture/capture_detail.h"
#include "vmp/landmarks/landmark_features.h"
#include "vmp/math/geometry.h"
#include "vmp/math/rotations.h"
#include "vmp/model/model_folder.h"
#include "vmp/motion/clips.h"

namespace {

using vmp::landmarks::kBodyLandmarks;
using vmp::landmarks::kLandmarkFeatures;

vmp::landmarks::FramePose random_pose(std::mt19937& rng) {
  std::uniform_real_distribution<float> px(50.f, 600.f), m(-0.8f, 0.8f), p(0.f, 1.f);
  vmp::landmarks::FramePose pose;
  pose.found = true;
  for (uint32_t j = 0; j < kBodyLandmarks; ++j) {
    pose.landmarks[j].x = px(rng), pose.landmarks[j].y = px(rng), pose.landmarks[j].visibility = p(rng);
    for (int k = 0; k < 3; ++k) pose.world[3 * j + k] = m(rng);
  }
  return pose;
}

TEST(LandmarkMirror, SwapsLeftAndRightAndFixesOnlyTheNose) {
  for (auto [a, b] : {std::pair{11u, 12u}, {23u, 24u}, {27u, 28u}, {31u, 32u}, {1u, 4u}, {3u, 6u}, {9u, 10u}, {7u, 8u}}) {
    EXPECT_EQ(vmp::landmarks::mirror_landmark(a), b);
    EXPECT_EQ(vmp::landmarks::mirror_landmark(b), a);
  }
  for (uint32_t j = 0; j < kBodyLandmarks; ++j) {
    EXPECT_EQ(vmp::landmarks::mirror_landmark(vmp::landmarks::mirror_landmark(j)), j) << j;
    EXPECT_EQ(vmp::landmarks::mirror_landmark(j) == j, j == 0) << j;
  }
}

// The features of a frame flipped left-right (x -> width - x in pixels, the world point's x negated, each
// landmark named after its mirror image) are the mirror of the frame's features: box and all.
TEST(LandmarkMirror, FeaturesOfTheFlippedFrameAreTheMirroredFeatures) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    const vmp::landmarks::FramePose pose = random_pose(rng);
    vmp::landmarks::FramePose flipped = pose;
    const float width = 640.f;
    for (uint32_t j = 0; j < kBodyLandmarks; ++j) {
      const uint32_t from = vmp::landmarks::mirror_landmark(j);
      flipped.landmarks[j] = pose.landmarks[from];
      flipped.landmarks[j].x = width - pose.landmarks[from].x;
      for (int k = 0; k < 3; ++k) flipped.world[3 * j + k] = (k == 0 ? -1.f : 1.f) * pose.world[3 * from + k];
    }
    float f[kBodyLandmarks * kLandmarkFeatures], mirrored[kBodyLandmarks * kLandmarkFeatures],
        want[kBodyLandmarks * kLandmarkFeatures], back[kBodyLandmarks * kLandmarkFeatures];
    vmp::landmarks::landmark_features(pose, vmp::landmarks::landmark_box(pose), f);
    vmp::landmarks::landmark_features(flipped, vmp::landmarks::landmark_box(flipped), want);
    vmp::landmarks::mirror_landmark_features(f, mirrored);
    vmp::landmarks::mirror_landmark_features(mirrored, back);
    for (uint32_t i = 0; i < kBodyLandmarks * kLandmarkFeatures; ++i) {
      EXPECT_NEAR(mirrored[i], want[i], 1e-5f) << "feature " << i % kLandmarkFeatures << " of landmark " << i / kLandmarkFeatures;
      EXPECT_EQ(back[i], f[i]);
    }
  }
}

// Every rotation R of the mirrored motion is F R' F (F = diag(-1, 1, 1)) of its joint's mirror image, the
// translation's x flips, the betas stay; twice gives the rows back.
TEST(MotionMirror, ConjugatesTheRotationsOfTheSwappedJoints) {
  std::mt19937 rng(3);
  std::normal_distribution<float> n(0.f, 1.f);
  const uint32_t T = 3;
  std::vector<float> f(T * vmp::kMotionFeatures);
  for (float& x : f) x = n(rng);
  for (uint32_t t = 0; t < T; ++t)
    for (uint32_t j = 0; j < 24; ++j) {  // proper rotations, as the generator's rows become when posed
      float R[9];
      vmp::rot::rot6d_to_matrix(&f[t * vmp::kMotionFeatures + 3 + 6 * j], R);
      vmp::rot::matrix_to_rot6d(R, &f[t * vmp::kMotionFeatures + 3 + 6 * j]);
    }
  std::vector<float> m = f;
  vmp::mirror_features(m.data(), T);
  const float F[3] = {-1, 1, 1};
  for (uint32_t t = 0; t < T; ++t) {
    const float* a = &f[t * vmp::kMotionFeatures];
    const float* b = &m[t * vmp::kMotionFeatures];
    EXPECT_EQ(b[0], -a[0]);
    EXPECT_EQ(b[1], a[1]);
    EXPECT_EQ(b[2], a[2]);
    for (uint32_t j = 0; j < 24; ++j) {
      float R[9], got[9];
      vmp::rot::rot6d_to_matrix(a + 3 + 6 * vmp::mirror_smpl_joint(j), R);
      vmp::rot::rot6d_to_matrix(b + 3 + 6 * j, got);
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[3 * r + c], F[r] * R[3 * r + c] * F[c], 1e-6f) << "joint " << j;
    }
    for (uint32_t k = 147; k < vmp::kMotionFeatures; ++k) EXPECT_EQ(b[k], a[k]);
  }
  EXPECT_EQ(vmp::mirror_smpl_joint(1), 2u);
  EXPECT_EQ(vmp::mirror_smpl_joint(21), 20u);
  EXPECT_EQ(vmp::mirror_smpl_joint(15), 15u);
  vmp::mirror_features(m.data(), T);
  EXPECT_EQ(m, f);
}

// The two passes agree where the mirrored-back clip rotation is within 90 degrees of the window's own.
TEST(MotionMirror, PassesAgreeWithinNinetyDegrees) {
  float aa[3] = {0.3f, -1.1f, 0.4f}, R[9];
  vmp::rot::axis_angle_to_matrix(aa, R);
  float own[6];
  vmp::rot::matrix_to_rot6d(R, own);
  const vmp::geo::Mat F = vmp::geo::rows({-1, 0, 0}, {0, 1, 0}, {0, 0, 1});
  for (auto [degrees, agree] : {std::pair{0.0, true}, {80.0, true}, {100.0, false}, {180.0, false}}) {
    // The window turned by `degrees` about the vertical, then seen in the mirror: F (Y R) F.
    const vmp::geo::Mat turned = vmp::geo::yaw_rotation(degrees * M_PI / 180) * vmp::geo::from_rows(R);
    float mirrored[9], d6[6];
    vmp::geo::to_rows(F * turned * F, mirrored);
    vmp::rot::matrix_to_rot6d(mirrored, d6);
    EXPECT_EQ(vmp::capture_detail::mirror_agrees(own, d6), agree) << degrees << " degrees apart";
  }
}

class CaptureWindowMirror : public vmp_test::DeviceTest {};

// One window of the shipped lifter and its generator, as the lifter is and averaged with its mirror image:
// the rows (camera-frame motion, camera) against the reference's. The betas (columns 147-156) are left out:
// the engine's generator gives each clip the mean of its frames' betas, the reference each frame its own.
TEST_F(CaptureWindowMirror, MatchesTheReferenceWithAndWithoutTheMirrorImage) {
  const std::string folder = vmp::shipped_capture_folder();
  ASSERT_FALSE(folder.empty()) << "no shipped capture model (vmp/data/capture)";
  VMP_TORCH_GOLDEN(path, "capture_window", folder + " 4");
  engine::SafetensorsFile golden(path);
  const std::vector<float> features = golden.read_f32("features");
  const uint32_t T = uint32_t(golden.info("features").shape.at(0));
  std::unique_ptr<vmp::Model> model = vmp::open_model(dev(), folder, "", "", nullptr);
  for (bool mirror : {false, true}) {
    vmp::geo::Vec up(0.0);
    const std::vector<float> rows = vmp::capture_detail::capture_window(*model, features, T, T, up, mirror);
    const std::vector<float> want = golden.read_f32(mirror ? "rows_mirror_average" : "rows");
    std::vector<float> got_cols, want_cols;
    for (uint32_t t = 0; t < T; ++t)
      for (uint32_t k = 0; k < vmp::capture_detail::kWidth; ++k)
        if (k < 147 || k >= vmp::kMotionFeatures) {
          got_cols.push_back(rows[t * vmp::capture_detail::kWidth + k]);
          want_cols.push_back(want[t * vmp::capture_detail::kWidth + k]);
        }
    EXPECT_TRUE(vmp_test::compare(got_cols, want_cols, vmp_test::model_tolerance(),
                                  mirror ? "window averaged with its mirror image" : "window"));
    // The prior's up, a unit vector per frame; the mean of two (the direct and the mirrored-back one) is shorter.
    if (mirror)
      EXPECT_TRUE(glm::length(up) > 0.5 * T && glm::length(up) <= T * (1 + 1e-6)) << glm::length(up);
    else
      EXPECT_NEAR(glm::length(up), double(T), 1e-4 * T);
  }
  std::remove(path.c_str());
}

}  // namespace
