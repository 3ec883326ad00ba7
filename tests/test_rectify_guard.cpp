// SPDX-License-Identifier: MIT
// The rectify guard (vmp/motion/rectify_guard.h): its noise level follows the noise put in, its weights
// take the input back exactly where a reconstruction strays beyond that noise, its blend ends on either
// motion, and with the shipped prior on a motion it reconstructs poorly the guarded rectify is no worse
// than its input while the unguarded one is.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/error.h"
#include "tests/kernel_check.h"
#include "vmp/body/synthetic_body.h"
#include "vmp/math/rotations.h"
#include "vmp/model/model_folder.h"
#include "vmp/model/prior_eval.h"
#include "vmp/model/prior_heldout.h"
#include "vmp/model/prior_tools.h"
#include "vmp/motion/clips.h"
#include "vmp/motion/rectify_guard.h"

namespace {

const std::string kWalk = std::string(VMP_SOURCE_DIR) + "/vmp/data/walk_35_03.npz";

vmp::MotionClip walk() { return vmp::load_motion(kWalk, vmp::make_synthetic_body().model); }

// The angle between two axis-angle rotations.
double angle_between(const float* a, const float* b) {
  float A[9], B[9];
  vmp::rot::axis_angle_to_matrix(a, A);
  vmp::rot::axis_angle_to_matrix(b, B);
  double trace = 0;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) trace += double(A[3 * k + i]) * B[3 * k + i];
  return std::acos(std::clamp((trace - 1) / 2, -1.0, 1.0));
}

TEST(RectifyGuard, NoiseLevelFollowsTheNoisePutIn) {
  const vmp::MotionClip clean = walk();
  const std::vector<double> none = vmp::rotation_noise(clean);
  const std::vector<double> small = vmp::rotation_noise(vmp::with_noise(clean, {0.05, 0, 7}));
  const std::vector<double> big = vmp::rotation_noise(vmp::with_noise(clean, {0.1, 0, 7}));
  for (int j = 0; j < 24; ++j) {
    EXPECT_LT(none[j], big[j] / 2) << "joint " << j << ": the clean walk's own turning is not noise";
    EXPECT_NEAR(big[j], 0.1 * std::sqrt(3.0), 0.03) << "joint " << j;  // 0.1 rad on each axis-angle component
    EXPECT_NEAR(big[j] / small[j], 2.0, 0.4) << "joint " << j;
  }
  vmp::MotionClip two = clean;
  two.frames = 2;
  two.poses.resize(144), two.trans.resize(6);
  EXPECT_EQ(vmp::rotation_noise(two), std::vector<double>(24, 0.0));
}

TEST(RectifyGuard, TakesTheInputBackWhereTheReconstructionStrays) {
  const vmp::MotionClip clean = walk();
  const vmp::MotionClip noisy = vmp::with_noise(clean, {0.1, 0.02, 3});
  // A "reconstruction": the clean motion (within the noise of the input everywhere), except the left
  // elbow (joint 18), turned 1.2 rad away on frames 40-59.
  vmp::MotionClip rect = clean;
  for (uint32_t t = 40; t < 60; ++t) rect.poses[size_t(t) * 72 + 3 * 18 + 1] += 1.2f;
  vmp::RectifyGuard guard;
  const std::vector<float> w = vmp::fallback_weights(noisy, rect, guard);
  double far = 0;
  int far_count = 0;
  ASSERT_EQ(w.size(), size_t(clean.frames) * 24);
  for (uint32_t t = 0; t < clean.frames; ++t)
    for (int j = 0; j < 24; ++j) {
      const float x = w[size_t(t) * 24 + j];
      ASSERT_GE(x, 0.f);
      ASSERT_LE(x, 1.f);
      if (j == 18 && t >= 44 && t < 56) {
        EXPECT_GT(x, 0.9f) << "frame " << t;
      }
      if (j == 18 && (t < 30 || t >= 70)) far += x, ++far_count;
    }
  std::printf("joint 18: mean share of the input away from the stray frames %.3f\n", far / far_count);
  EXPECT_LT(far / far_count, 0.25);
  double other = 0;
  for (uint32_t t = 0; t < clean.frames; ++t)
    for (int j = 0; j < 24; ++j)
      if (j != 18) other += w[size_t(t) * 24 + j];
  std::printf("other joints: mean share of the input %.3f\n", other / (clean.frames * 23));
  EXPECT_LT(other / (clean.frames * 23), 0.35) << "where the reconstruction lies within the noise, it keeps most of the weight";
  // Blended: the stray stretch becomes the input's, the rest stays the reconstruction.
  const vmp::MotionClip out = vmp::blend_towards_input(noisy, rect, w);
  EXPECT_LT(angle_between(&out.poses[50 * 72 + 54], &noisy.poses[50 * 72 + 54]), 0.1);
  EXPECT_LT(angle_between(&out.poses[10 * 72 + 54], &rect.poses[10 * 72 + 54]), 0.1);
  vmp::RectifyGuard off;
  off.enabled = false;
  EXPECT_EQ(vmp::fallback_weights(noisy, rect, off), std::vector<float>(w.size(), 0.f));
}

TEST(RectifyGuard, BlendEndsOnEitherMotionAndHalvesTheTurn) {
  const vmp::MotionClip a = walk(), b = vmp::with_noise(a, {0.3, 0.1, 5});
  const size_t n = size_t(a.frames) * 24;
  const vmp::MotionClip none = vmp::blend_towards_input(b, a, std::vector<float>(n, 0.f));
  const vmp::MotionClip all = vmp::blend_towards_input(b, a, std::vector<float>(n, 1.f));
  const vmp::MotionClip half = vmp::blend_towards_input(b, a, std::vector<float>(n, 0.5f));
  for (uint32_t t = 0; t < a.frames; t += 7)
    for (int j = 0; j < 24; ++j) {
      const size_t at = size_t(t) * 72 + 3 * j;
      EXPECT_EQ(none.poses[at], a.poses[at]);
      EXPECT_LT(angle_between(&all.poses[at], &b.poses[at]), 1e-3);
      const double whole = angle_between(&a.poses[at], &b.poses[at]);
      EXPECT_NEAR(angle_between(&half.poses[at], &a.poses[at]), whole / 2, 1e-3);
      EXPECT_NEAR(angle_between(&half.poses[at], &b.poses[at]), whole / 2, 1e-3);
    }
  EXPECT_NEAR(half.trans[30], 0.5f * (a.trans[30] + b.trans[30]), 1e-6);
  vmp::MotionClip shorter = a;
  shorter.frames -= 1;
  shorter.poses.resize(size_t(shorter.frames) * 72), shorter.trans.resize(size_t(shorter.frames) * 3);
  EXPECT_THROW(vmp::fallback_weights(shorter, a, {}), engine::Error);
  EXPECT_THROW(vmp::blend_towards_input(a, b, std::vector<float>(3, 0.f)), engine::Error);
  vmp::RectifyGuard bad;
  bad.smooth_s = -1;
  EXPECT_THROW(vmp::fallback_weights(a, b, bad), engine::Error);
}

// The residual is the rms over joints of each frame's turn: 0 on the motion itself; with a quarter of the
// joints turned by 20 degrees in one frame, sqrt(6 * 20^2 / 24) = 10 degrees there and 0 elsewhere.
TEST(RectifyGuard, PriorResidualIsTheRmsTurnPerFrame) {
  const vmp::MotionClip a = walk();
  for (float r : vmp::prior_residual_deg(a, a)) EXPECT_NEAR(r, 0.0, 0.05);
  vmp::MotionClip b = a;
  const uint32_t frame = a.frames / 3;
  for (int j = 0; j < 24; j += 4) {
    float R[9], turn[9], out[9];
    const float* aa = &a.poses[size_t(frame) * 72 + 3 * j];
    vmp::rot::axis_angle_to_matrix(aa, R);
    const float axis_angle[3] = {0.f, float(20 * M_PI / 180), 0.f};
    vmp::rot::axis_angle_to_matrix(axis_angle, turn);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        out[3 * r + c] = 0;
        for (int k = 0; k < 3; ++k) out[3 * r + c] += R[3 * r + k] * turn[3 * k + c];
      }
    vmp::rot::matrix_to_axis_angle(out, &b.poses[size_t(frame) * 72 + 3 * j]);
  }
  const std::vector<float> r = vmp::prior_residual_deg(b, a);
  ASSERT_EQ(r.size(), a.frames);
  EXPECT_NEAR(r[frame], 10.0, 0.05);
  EXPECT_NEAR(r[frame + 1], 0.0, 0.05);
  vmp::MotionClip shorter = a;
  shorter.frames -= 1;
  EXPECT_THROW(vmp::prior_residual_deg(shorter, a), engine::Error);
}

class RectifyGuardOnThePrior : public vmp_test::DeviceTest {};

// CMU 131_01, a high-knee walk the shipped prior reconstructs poorly: with the README's noise, the
// unguarded rectify makes it worse than the noisy input; the guarded one does not, and still removes
// most of the jitter.
TEST_F(RectifyGuardOnThePrior, RectifyIsNoWorseThanItsInput) {
  const std::string prior = vmp::shipped_prior_folder();
  ASSERT_FALSE(prior.empty()) << "vmp/data/prior is missing";
  const vmp::BodyModel body = vmp::make_synthetic_body().model;
  const vmp::MotionClip clean = vmp::load_motion(std::string(VMP_SOURCE_DIR) + "/vmp/data/walk_131_01.npz", body);
  const vmp::MotionClip noisy = vmp::with_noise(clean, {0.1, 0.02, 1});
  std::unique_ptr<vmp::Model> model = vmp::open_model(dev(), prior, "", "", nullptr);
  model->set_body(std::make_shared<vmp::BodyModel>(body));
  vmp::WindowOptions raw, guarded;
  raw.guard.enabled = false;
  const vmp::MotionErrors before = vmp::compare_motions(*model, noisy, clean);
  const vmp::MotionErrors unguarded = vmp::compare_motions(*model, vmp::rectify_motion(*model, noisy, raw), clean);
  const vmp::MotionErrors after = vmp::compare_motions(*model, vmp::rectify_motion(*model, noisy, guarded), clean);
  std::printf("noisy: MPJPE %.1f mm, accel error %.1f; rectified without the guard: %.1f mm, %.1f; with it: %.1f mm, %.1f\n",
              before.mpjpe, before.accel_error, unguarded.mpjpe, unguarded.accel_error, after.mpjpe, after.accel_error);
  const vmp::MotionErrors smoothed = vmp::compare_motions(*model, vmp::denoised_input(noisy), clean);
  const vmp::MotionErrors clean_in = vmp::compare_motions(*model, vmp::rectify_motion(*model, clean, guarded), clean);
  std::printf("the guard's fallback alone (the denoised input): %.1f mm, %.1f; the clean walk rectified: %.1f mm\n",
              smoothed.mpjpe, smoothed.accel_error, clean_in.mpjpe);
  EXPECT_GT(unguarded.mpjpe, before.mpjpe) << "the case the guard is for: the prior alone makes this clip worse";
  EXPECT_LT(clean_in.mpjpe, 10.0) << "a clean motion has nothing to remove: the guard gives it back";
  EXPECT_LE(after.mpjpe, before.mpjpe);
  EXPECT_LT(after.accel_error, before.accel_error / 2);
}

}  // namespace
