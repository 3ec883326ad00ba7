// SPDX-License-Identifier: MIT
// The held-out evaluation of the motion prior (vmp/model/prior_heldout.h) on a dataset made here from
// two sources: per-source rows and their frame-weighted "all", each figure the same as the one-clip
// calls it stands for (rectify + compare_motions), the noise model's statistics, samples and
// interpolation; and a split with no clips is a clear error.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "engine/error.h"
#include "tests/kernel_check.h"
#include "vmp/model/model_folder.h"
#include "vmp/model/prior_heldout.h"
#include "vmp/motion/clips.h"
#include "vmp/motion/dataset.h"

namespace {

namespace fs = std::filesystem;

const std::string kWalk = std::string(VMP_SOURCE_DIR) + "/vmp/data/walk_131_01.npz";

class PriorHeldout : public vmp_test::DeviceTest {};

vmp::MotionClip frames_of(const vmp::MotionClip& m, uint32_t first, uint32_t count) {
  vmp::MotionClip c = m;
  c.frames = count;
  c.poses.assign(m.poses.begin() + first * 72, m.poses.begin() + (first + count) * 72);
  c.trans.assign(m.trans.begin() + first * 3, m.trans.begin() + (first + count) * 3);
  return c;
}

TEST(MotionNoise, HasTheAskedSpreadAndIsSeeded) {
  vmp::MotionClip m;
  m.frames = 4001;
  m.fps = 25;
  m.poses.assign(size_t(m.frames) * 72, 0.25f);
  m.trans.assign(size_t(m.frames) * 3, -1.f);
  const vmp::MotionClip a = vmp::with_noise(m, {0.1, 0.02, 3}), b = vmp::with_noise(m, {0.1, 0.02, 3}),
                        c = vmp::with_noise(m, {0.1, 0.02, 4});
  EXPECT_EQ(a.poses, b.poses);
  EXPECT_NE(a.poses, c.poses);
  auto spread = [](const std::vector<float>& x, float centre) {
    double s = 0, s2 = 0;
    for (float v : x) s += v - centre, s2 += double(v - centre) * (v - centre);
    const double mean = s / x.size();
    return std::pair<double, double>{mean, std::sqrt(s2 / x.size() - mean * mean)};
  };
  const auto [pm, ps] = spread(a.poses, 0.25f);
  const auto [tm, ts] = spread(a.trans, -1.f);
  EXPECT_NEAR(pm, 0, 0.002);
  EXPECT_NEAR(ps, 0.1, 0.002);
  EXPECT_NEAR(tm, 0, 0.002);
  EXPECT_NEAR(ts, 0.02, 0.001);
  const vmp::MotionClip none = vmp::with_noise(m, {0, 0, 1});
  EXPECT_EQ(none.poses, m.poses);
  EXPECT_EQ(none.trans, m.trans);
}

TEST(FrameWeightedMean, WeighsByFrames) {
  vmp::MotionErrors a, b;
  a.frames = 10, a.mpjpe = 10, a.accel_error = 1;
  b.frames = 30, b.mpjpe = 50, b.accel_error = 5;
  const vmp::MotionErrors m = vmp::frame_weighted_mean({a, b});
  EXPECT_EQ(m.frames, 40u);
  EXPECT_DOUBLE_EQ(m.mpjpe, 40);
  EXPECT_DOUBLE_EQ(m.accel_error, 4);
  EXPECT_EQ(vmp::frame_weighted_mean({}).frames, 0u);
}

TEST_F(PriorHeldout, RowsAreTheOneClipFiguresPerSourceAndFrameWeightedOverAll) {
  const fs::path root = fs::path(testing::TempDir()) / "vmp_heldout_root", out = fs::path(testing::TempDir()) / "vmp_heldout_ds";
  fs::remove_all(root);
  fs::remove_all(out);
  fs::create_directories(root / "first");
  fs::create_directories(root / "second");
  vmp::Model model(dev(), vmp::random_model("tiny"));
  const vmp::MotionClip walk = vmp::load_motion(kWalk, *model.body());
  ASSERT_EQ(walk.frames, 75u);
  // Three clips of awkward lengths (one shorter than the tiny model's window), two sources.
  const vmp::MotionClip c1 = frames_of(walk, 0, 41), c2 = frames_of(walk, 41, 7), c3 = frames_of(walk, 48, 27);
  vmp::save_motion_npz((root / "first" / "a.npz").string(), c1);
  vmp::save_motion_npz((root / "first" / "b.npz").string(), c2);
  vmp::save_motion_npz((root / "second" / "c.npz").string(), c3);
  vmp::DatasetOptions o;
  o.validation = 0.999;  // every take held out
  vmp::build_dataset({root.string()}, out.string(), *model.body(), o);

  vmp::HeldoutOptions h;
  h.samples = 3;
  h.interpolation_steps = 4;
  size_t progress_calls = 0;
  h.progress = [&](size_t done, size_t total) {
    ++progress_calls;
    EXPECT_EQ(total, 3u);
    EXPECT_LE(done, total);
  };
  const vmp::HeldoutReport r = vmp::evaluate_prior_heldout(model, out.string(), h);
  EXPECT_EQ(progress_calls, 3u);
  ASSERT_EQ(r.rows.size(), 3u);
  EXPECT_EQ(r.rows[0].source, "first");
  EXPECT_EQ(r.rows[1].source, "second");
  EXPECT_EQ(r.rows[2].source, "all");
  EXPECT_EQ(r.rows[0].clips, 2u);
  EXPECT_EQ(r.rows[0].reconstructed.frames, 48u);
  EXPECT_EQ(r.rows[2].noisy.frames, 75u);
  EXPECT_NEAR(r.rows[2].minutes, 75 / 25.0 / 60, 1e-9);

  // "second" holds one clip (the dataset's third; the noise seed mixes in the clip's place, 2).
  const vmp::MotionClip clean = vmp::load_motion((out / "clips" / "second__second_c.npz").string(), *model.body());
  vmp::WindowOptions prior_alone = h.window;  // the clean reconstruction is the prior's own, never guarded
  prior_alone.guard.enabled = false;
  const vmp::MotionErrors recon = vmp::compare_motions(model, vmp::rectify_motion(model, clean, prior_alone), clean);
  vmp::MotionNoise noise = h.noise;
  noise.seed = 2;
  const vmp::MotionClip noisy = vmp::with_noise(clean, noise);
  const vmp::MotionErrors before = vmp::compare_motions(model, noisy, clean);
  const vmp::MotionErrors after = vmp::compare_motions(model, vmp::rectify_motion(model, noisy, h.window), clean);
  EXPECT_NEAR(r.rows[1].reconstructed.mpjpe, recon.mpjpe, 1e-6 * recon.mpjpe);
  EXPECT_NEAR(r.rows[1].noisy.mpjpe, before.mpjpe, 1e-6 * before.mpjpe);
  EXPECT_NEAR(r.rows[1].rectified.accel_error, after.accel_error, 1e-6 * after.accel_error);
  const vmp::MotionErrors smoothed = vmp::compare_motions(model, vmp::denoised_input(noisy), clean);
  EXPECT_NEAR(r.rows[1].smoothed.mpjpe, smoothed.mpjpe, 1e-6 * smoothed.mpjpe);
  EXPECT_GT(before.mpjpe, 20);  // 0.1 rad on every component is a visible error
  for (const auto& w : r.rows)
    for (double v : {w.reconstructed.mpjpe, w.reconstructed.pa_mpjpe, w.noisy.mpjpe, w.rectified.mpjpe}) EXPECT_TRUE(std::isfinite(v));
  const double all = (r.rows[0].rectified.mpjpe * 48 + r.rows[1].rectified.mpjpe * 27) / 75;
  EXPECT_NEAR(r.rows[2].rectified.mpjpe, all, 1e-9 * all);

  ASSERT_EQ(r.samples.size(), 3u);
  EXPECT_EQ(r.samples[0].frames, model.motion_config().frames);
  EXPECT_GT(r.apd_samples, 0);
  EXPECT_GT(r.apd_heldout, 0);  // the two clips long enough for a window differ
  EXPECT_EQ(r.interpolation_from, "first");
  EXPECT_EQ(r.interpolation_to, "second");
  EXPECT_EQ(r.interpolation.size(), 4u);
  EXPECT_TRUE(std::isfinite(r.accel_interpolation));

  h.split = "train";
  try {
    vmp::evaluate_prior_heldout(model, out.string(), h);
    FAIL() << "an empty split must be an error";
  } catch (const engine::Error& e) {
    EXPECT_NE(std::string(e.what()).find("no clips in its 'train' split"), std::string::npos) << e.what();
  }
  EXPECT_THROW(vmp::evaluate_prior_heldout(model, (root / "first").string(), h), engine::Error);  // no dataset.json
}

}  // namespace
