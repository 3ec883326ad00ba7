// SPDX-License-Identifier: MIT
// Live capture (vmp/capture/capture_stream.h) against batch capture of the same frames, with the shipped
// landmark lifter and BlazePose full: the same motion, given back while the frames still arrive; and the
// bad-stream cases (timestamps going back, dropped frames, a frame of another size, pushes after the end).
#include "vmp/capture/capture_stream.h"

#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "engine/error.h"
#include "tests/kernel_check.h"
#include "vmp/body/synthetic_body.h"
#include "vmp/model/model_folder.h"

namespace {

const std::string kSquats = std::string(VMP_SOURCE_DIR) + "/vmp/data/video/pose_squats.mp4";

class LiveCapture : public vmp_test::DeviceTest {
 protected:
  void SetUp() override {
    ASSERT_FALSE(vmp::shipped_capture_folder().empty()) << "vmp/data/capture is missing";
    ASSERT_FALSE(vmp::shipped_landmarks_folder().empty()) << "vmp/data/landmarks is missing";
    model_ = vmp::open_model(dev(), vmp::shipped_capture_folder(), "", "", nullptr);
    model_->set_body(std::make_shared<vmp::BodyModel>(vmp::make_synthetic_body().model));
    options_.blazepose.landmark_weights = vmp::shipped_landmarks_folder() + "/pose_landmark_full.safetensors";
    options_.blazepose.detector_weights = vmp::shipped_landmarks_folder() + "/pose_detection.safetensors";
  }
  std::vector<cv::Mat> frames(size_t most = 0) {
    vmp::FrameSource src(kSquats);
    fps_ = src.fps();
    std::vector<cv::Mat> out;
    for (cv::Mat f; (most == 0 || out.size() < most) && src.read(f);) out.push_back(f.clone());
    return out;
  }
  std::unique_ptr<vmp::Model> model_;
  vmp::CaptureOptions options_;
  double fps_ = 0;
};

// Pelvis-relative joints in the camera frame: what does not depend on the world each capture chose.
std::array<float, 72> in_camera(const float* joints, const std::array<float, 9>& R) {
  std::array<float, 72> out{};
  for (int j = 0; j < 24; ++j)
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) out[3 * j + r] += R[3 * r + k] * (joints[3 * j + k] - joints[k]);
  return out;
}

TEST_F(LiveCapture, EqualsBatchCaptureWhileTheFramesArrive) {
  const std::vector<cv::Mat> all = frames();
  vmp::FrameSource memory(all, fps_);
  const vmp::VideoMotion batch = vmp::capture_video(*model_, memory, options_);
  for (uint32_t settle : {1u, vmp::CaptureStream::kSettleWindows}) {
  vmp::CaptureStream stream(*model_, options_, settle);
  std::vector<vmp::StreamFrame> got;
  size_t before_end = 0, worst_lag = 0, first_out = all.size();
  for (size_t i = 0; i < all.size(); ++i) {
    for (vmp::StreamFrame& f : stream.push(all[i], double(i) / fps_)) {
      worst_lag = std::max(worst_lag, i - f.index);
      if (f.index > 0) first_out = std::min(first_out, i);
      got.push_back(std::move(f));
    }
    before_end = got.size();
  }
  for (vmp::StreamFrame& f : stream.finish()) got.push_back(std::move(f));
  ASSERT_EQ(got.size(), all.size());
  EXPECT_GT(before_end, all.size() / 2) << "most frames should be final before the stream ends";
  EXPECT_LE(double(worst_lag) / fps_, stream.first_latency_s() + 1.0 / fps_) << "no frame waits longer than stated";
  double px = 0, px_max = 0, mm = 0;
  for (size_t t = 0; t < got.size(); ++t) {
    EXPECT_EQ(got[t].index, t);
    EXPECT_EQ(got[t].found, batch.poses[t].found);
    for (int k = 0; k < 48; ++k) {
      const double d = std::abs(got[t].joints_2d[k] - batch.joints_2d[t * 48 + k]);
      px += d / (48.0 * got.size());
      px_max = std::max(px_max, d);
    }
    const auto a = in_camera(got[t].joints.data(), stream.camera_rotation());
    const auto b = in_camera(&batch.joints[t * 72], batch.camera_rotation);
    for (int j = 0; j < 24; ++j)
      mm += 1000 * std::hypot(a[3 * j] - b[3 * j], a[3 * j + 1] - b[3 * j + 1], a[3 * j + 2] - b[3 * j + 2]) / (24.0 * got.size());
  }
  std::printf("settle %u: %zu frames at %.1f fps, %zu final before the end, the longest wait %zu frames (stated latency %.2f s, "
              "%.2f s for the first); against batch capture: 2-D %.3f px mean, %.3f px max, joints %.3f mm\n",
              settle, got.size(), fps_, before_end, worst_lag, stream.latency_s(), stream.first_latency_s(), px, px_max, mm);
  // The same windows and blend; only the world and the betas differ (fixed from the first windows here,
  // from the whole video in batch capture).
  if (settle == vmp::CaptureStream::kSettleWindows) {
    // Measured with lifter run 5 and the fit to the image points (capture's default since 2026-12-24): 1.70 px
    // mean, 10.3 px max, 6.3 mm (settling on 1 window: 0.65 px, 3.7 px, 2.4 mm); without the fit (--fit 0) 0.93 /
    // 8.1 / 3.8 (1 window: 1.66 / 9.5 / 4.6). The fit moves each window's latent on its own, and with it the
    // window's betas (not measured apart): what the stream keeps from its first windows can differ more from what
    // batch capture takes from the whole video. The max is one
    // coordinate of one joint in one frame and moves with the weights; the mean is the measure.
    EXPECT_LT(px, 2.0);
    EXPECT_LT(px_max, 12.0);
    EXPECT_LT(mm, 7.5);
  }
  }
}

TEST_F(LiveCapture, AShortStreamIsExactlyBatchCapture) {
  const std::vector<cv::Mat> few = frames(6);  // at the video's 5 fps, 26 ticks: fewer than one window
  vmp::FrameSource memory(few, fps_);
  const vmp::VideoMotion batch = vmp::capture_video(*model_, memory, options_);
  vmp::CaptureStream stream(*model_, options_);
  for (size_t i = 0; i < few.size(); ++i) EXPECT_TRUE(stream.push(few[i], double(i) / fps_).empty());
  const std::vector<vmp::StreamFrame> got = stream.finish();
  ASSERT_EQ(got.size(), few.size());
  for (size_t t = 0; t < got.size(); ++t)
    for (int k = 0; k < 72; ++k) EXPECT_NEAR(got[t].joints[k], batch.joints[t * 72 + k], 1e-5) << t;
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(stream.camera_rotation()[k], batch.camera_rotation[k], 1e-6);
  EXPECT_TRUE(stream.finish().empty()) << "finishing twice gives nothing more";
  EXPECT_THROW(stream.push(few[0], 100.0), engine::Error);
}

TEST_F(LiveCapture, BadStreamsAreSkippedOrRefused) {
  const std::vector<cv::Mat> some = frames(30);
  vmp::CaptureStream stream(*model_, options_);
  size_t out = 0;
  std::vector<vmp::StreamFrame> early, finals;
  for (size_t i = 0; i < some.size(); ++i) {
    if (i % 4 == 3) continue;  // dropped frames: the timestamps jump, the ticks interpolate across
    std::vector<vmp::StreamFrame> got = stream.push(some[i], double(i) / fps_);
    out += got.size();
    finals.insert(finals.end(), got.begin(), got.end());
    if (i == 20) {  // the low-latency view of the frames not final yet: each of them, flagged
      early = stream.provisional();
      EXPECT_EQ(early.size(), stream.frames_in() - stream.frames_out());
      EXPECT_EQ(stream.frames_out(), out) << "provisional() makes nothing final";
    }
    if (i == 10) {
      EXPECT_TRUE(stream.push(some[i], double(i) / fps_).empty());        // the same timestamp again
      EXPECT_TRUE(stream.push(some[i - 1], double(i - 1) / fps_).empty());  // a timestamp going back
    }
  }
  EXPECT_EQ(stream.skipped(), 2u);
  cv::Mat small;
  cv::resize(some[0], small, cv::Size(some[0].cols / 2, some[0].rows / 2));
  EXPECT_THROW(stream.push(small, 100.0), engine::Error);
  EXPECT_THROW(stream.push(cv::Mat(), 100.0), engine::Error);
  const std::vector<vmp::StreamFrame> rest = stream.finish();
  EXPECT_EQ(out + rest.size(), stream.frames_in()) << "every frame pushed and not skipped comes back";
  finals.insert(finals.end(), rest.begin(), rest.end());
  ASSERT_FALSE(early.empty());
  double px = 0;
  for (const vmp::StreamFrame& e : early) {
    ASSERT_LT(e.index, finals.size());
    const vmp::StreamFrame& f = finals[e.index];
    EXPECT_TRUE(e.provisional);
    EXPECT_FALSE(f.provisional);
    for (float x : f.joints) ASSERT_TRUE(std::isfinite(x));
    for (int j = 0; j < 24; ++j)
      px += std::hypot(e.joints_2d[2 * j] - f.joints_2d[2 * j], e.joints_2d[2 * j + 1] - f.joints_2d[2 * j + 1]) /
            (24.0 * early.size());
  }
  std::printf("%zu provisional frames, %.1f px from their final poses on average\n", early.size(), px);
  EXPECT_LT(px, 40.0);
}

}  // namespace
