// SPDX-License-Identifier: MIT
// Subjects, actions and kinds from the sources' naming conventions and from the motion's root path,
// and the balanced sampling weights (vmp/motion/motion_kind.h).
#include "vmp/motion/motion_kind.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace {

// A root path: `frames` frames at 25 fps moving at `speed` m/s along x, with a bump of `hop` metres in
// height every second.
vmp::MotionClip root_path(uint32_t frames, double speed, double hop) {
  vmp::MotionClip m;
  m.frames = frames;
  m.fps = 25;
  m.poses.assign(size_t(frames) * 72, 0.0f);
  for (uint32_t t = 0; t < frames; ++t) {
    const double s = t / 25.0, phase = s - std::floor(s);
    m.trans.push_back(float(speed * s));
    m.trans.push_back(float(0.9 + (phase < 0.3 ? hop * std::sin(phase / 0.3 * M_PI) : 0.0)));
    m.trans.push_back(0.0f);
  }
  return m;
}

TEST(MotionKind, NamesFromEachSourcesConvention) {
  EXPECT_EQ(vmp::subject_of("hdm05", "HDM_mm_squat1Reps_003_120"), "hdm05 mm");
  EXPECT_EQ(vmp::action_of("hdm05", "HDM_mm_squat1Reps_003_120"), "squat1Reps");
  EXPECT_EQ(vmp::subject_of("bandai", "dataset-1_walk-back_happy_001"), "bandai");
  EXPECT_EQ(vmp::action_of("bandai", "dataset-1_walk-back_happy_001"), "walk-back");
  EXPECT_EQ(vmp::subject_of("cmu-daz", "02_01"), "cmu 02");
  EXPECT_EQ(vmp::subject_of("cmu", "131_01_walk"), "cmu 131");
  EXPECT_EQ(vmp::subject_of("cmu-asf-amc", "2_01"), "cmu 02");
  EXPECT_EQ(vmp::action_of("cmu-daz", "02_01"), "");
  EXPECT_EQ(vmp::subject_of("cmu-daz", "salsa_01"), "cmu salsa");
  EXPECT_EQ(vmp::action_of("cmu-daz", "salsa_01"), "salsa");
  EXPECT_EQ(vmp::subject_of("mine", "take"), "mine");
  EXPECT_EQ(vmp::action_of("mine", "take"), "");
  EXPECT_EQ(vmp::database_of("cmu-daz"), "cmu");
  EXPECT_EQ(vmp::database_of("hdm05"), "hdm05");
}

TEST(MotionKind, KindFromTheActionElseFromTheRoot) {
  const vmp::MotionClip still = root_path(101, 0.0, 0.0);
  EXPECT_EQ(vmp::kind_of("walk-back", still), "walks and runs");
  EXPECT_EQ(vmp::kind_of("hopBothLegs1hops", still), "jumps and hops");
  EXPECT_EQ(vmp::kind_of("lieDownFloor", still), "floor work");
  EXPECT_EQ(vmp::kind_of("salsa", still), "dance");
  EXPECT_EQ(vmp::kind_of("rotateArmsBothBackward1Reps", still), "gestures");
  EXPECT_EQ(vmp::kind_of("", still), "other");
  EXPECT_EQ(vmp::kind_of("", root_path(101, 1.3, 0.04)), "walks and runs") << "a walk's bounce is no hop";
  EXPECT_EQ(vmp::kind_of("", root_path(101, 0.0, 0.35)), "jumps and hops");
  EXPECT_EQ(vmp::kind_of("", root_path(101, 0.2, 0.0)), "other") << "slower than a walk";
  EXPECT_EQ(vmp::kind_of("", root_path(1, 0.0, 0.0)), "other");
  for (const char* k : {"walks and runs", "jumps and hops", "floor work", "other"})
    EXPECT_NE(std::find(vmp::motion_kinds().begin(), vmp::motion_kinds().end(), k), vmp::motion_kinds().end()) << k;
}

TEST(MotionKind, WeightsBalanceDatabasesThenKindsThenLength) {
  // Database a: 16 minutes of walks in two clips (4 and 12) and 1 minute of hops; database b: 4 minutes.
  const std::vector<vmp::WeightedClip> clips = {
      {"a", "walks and runs", 4}, {"a", "walks and runs", 12}, {"a", "jumps and hops", 1}, {"b", "dance", 4}, {"b", "dance", 0}};
  const std::vector<double> w = vmp::balanced_weights(clips);
  ASSERT_EQ(w.size(), clips.size());
  EXPECT_NEAR(std::accumulate(w.begin(), w.end(), 0.0), 1.0, 1e-12);
  const double a = std::sqrt(17.0) / (std::sqrt(17.0) + 2), b = 2 / (std::sqrt(17.0) + 2);
  EXPECT_NEAR(w[0] + w[1] + w[2], a, 1e-12);
  EXPECT_NEAR(w[3] + w[4], b, 1e-12);
  EXPECT_NEAR(w[2], a * 1 / (4 + 1), 1e-12) << "hops: sqrt(1) of sqrt(16) + sqrt(1)";
  EXPECT_NEAR(w[1], 3 * w[0], 1e-12) << "within a cell, in proportion to length";
  EXPECT_EQ(w[4], 0.0);
  EXPECT_GT(w[2] / 1, w[0] / 4) << "a minute of a rare kind is drawn more often than a minute of a common one";
  EXPECT_TRUE(vmp::balanced_weights({}).empty());
}

}  // namespace
