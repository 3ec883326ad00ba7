// SPDX-License-Identifier: MIT
// The metrics (vmp/motion/metrics.h): hand-worked small cases, then the same numbers as
// vmp/reference/metrics.py (PyTorch, SVD-based Procrustes) on seeded random joints.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/safetensors.h"
#include "tests/torch_golden.h"
#include "vmp/motion/metrics.h"

namespace {

TEST(Metrics, HandWorkedCases) {
  // One frame, two points; pred is gt shifted by (3, 4, 0): distance 5 each.
  const std::vector<float> gt = {0, 0, 0, 1, 0, 0}, pred = {3, 4, 0, 4, 4, 0};
  EXPECT_DOUBLE_EQ(vmp::mean_distance(pred, gt, 1, 2), 5.0);
  EXPECT_NEAR(vmp::mpjpe(pred, gt, 1, 2, {0}), 0.0, 1e-12);  // the shift is the root's: aligned away
  // Root-aligned on point 0: point 1 is (1,0,0) vs (2,0,0) after a stretch.
  const std::vector<float> stretched = {0, 0, 0, 2, 0, 0};
  EXPECT_NEAR(vmp::mpjpe(stretched, gt, 1, 2, {0}), 0.5, 1e-12);
  // Procrustes undoes scale, rotation and translation: a triangle turned 90 degrees about z, doubled, moved.
  const std::vector<float> tri = {0, 0, 0, 1, 0, 0, 0, 2, 0}, moved = {5, 5, 5, 5, 7, 5, 1, 5, 5};
  EXPECT_NEAR(vmp::pa_mpjpe(moved, tri, 1, 3), 0.0, 1e-6);
  // Constant velocity has no acceleration; one jolt of 1 at frame 2 of 5 shows in frames 1..3.
  std::vector<float> line(5 * 3, 0.f), jolt(5 * 3, 0.f);
  for (int t = 0; t < 5; ++t) line[3 * t] = jolt[3 * t] = float(t);
  jolt[3 * 2 + 1] = 1;
  EXPECT_NEAR(vmp::accel(line, 5, 1), 0.0, 1e-12);
  EXPECT_NEAR(vmp::accel_error(jolt, line, 5, 1), (1 + 2 + 1) / 3.0, 1e-12);
  EXPECT_EQ(vmp::accel_error({0, 0, 0, 1, 1, 1}, {0, 0, 0, 2, 2, 2}, 2, 1), 0.0);  // too short: 0, not NaN
  // APD of three samples at 0, 3 and 4 along different axes: pairs 3, 4, 5.
  EXPECT_NEAR(vmp::apd({{0, 0, 0}, {3, 0, 0}, {0, 4, 0}}), 4.0, 1e-12);
  EXPECT_EQ(vmp::apd({{1, 2, 3}}), 0.0);
}

TEST(Metrics, AgreeWithTheReference) {
  VMP_TORCH_GOLDEN(path, "metrics");
  const engine::SafetensorsFile g(path);
  const size_t T = 9, J = 14;
  auto ref = [&](const char* name) { return double(g.read_f32(name)[0]); };
  const auto gt = g.read_f32("gt"), pred = g.read_f32("pred");
  EXPECT_NEAR(vmp::mpjpe(pred, gt, T, J, {2, 3}), ref("mpjpe"), 1e-6);
  EXPECT_NEAR(vmp::pa_mpjpe(pred, gt, T, J), ref("pa_mpjpe"), 1e-6);
  EXPECT_NEAR(vmp::pa_mpjpe(g.read_f32("similar"), gt, T, J), ref("pa_similar"), 1e-5);
  EXPECT_LT(ref("pa_similar"), 1e-5);
  // A mirror image is not a rotation: both keep the reflection and report the same error.
  EXPECT_NEAR(vmp::pa_mpjpe(g.read_f32("mirrored"), gt, T, J), ref("pa_mirrored"), 1e-6);
  EXPECT_GT(ref("pa_mirrored"), 0.1);
  EXPECT_NEAR(vmp::accel_error(pred, gt, T, J), ref("accel_error"), 1e-6);
  EXPECT_NEAR(vmp::accel(pred, T, J), ref("accel"), 1e-5);
  const auto s = g.read_f32("samples");
  std::vector<std::vector<float>> samples;
  for (size_t k = 0; k < 5; ++k) samples.emplace_back(s.begin() + k * s.size() / 5, s.begin() + (k + 1) * s.size() / 5);
  EXPECT_NEAR(vmp::apd(samples), ref("apd"), 1e-5);
  std::remove(path.c_str());
}

}  // namespace
