// SPDX-License-Identifier: MIT
#include "vmp/capture/capture_stream.h"

#include <algorithm>
#include <cmath>

#include "engine/error.h"
#include "vmp/capture/capture_detail.h"
#include "vmp/landmarks/landmark_features.h"
#include "vmp/motion/clip_windows.h"

namespace vmp {

using capture_detail::kModelFps;
using capture_detail::kWidth;

struct CaptureStream::Input {
  double seconds = 0;
  landmarks::FramePose pose;
  std::vector<float> features;  // the lifter's input for this frame (the nearest found frame's landmarks)
  CropWindow crop;
};

CaptureStream::CaptureStream(Model& model, const CaptureOptions& o, uint32_t settle_windows)
    : model_(model), options_(o), settle_windows_(std::max(1u, settle_windows)) {
  const VideoEncoderConfig& vc = model.video_config();
  if (vc.kind != "landmarks")
    VMP_FAIL("live capture needs a landmark lifter (video encoder kind \"landmarks\"); this model's is \"" + vc.kind + "\"");
  capture_detail::check_lifter_landmarks(vc);
  const capture_detail::WindowSizes sizes = capture_detail::window_sizes(o, vc);
  window_ = sizes.window, overlap_ = sizes.overlap;
  tracker_ = std::make_unique<landmarks::PoseTracker>(model.device(), o.blazepose);
  blend_ = std::make_unique<WindowBlender>(0, kWidth, 0);
}

CaptureStream::~CaptureStream() = default;

double CaptureStream::latency_s() const { return (window_ + 2) / kModelFps; }

double CaptureStream::first_latency_s() const {
  return (double(settle_windows_ - 1) * (window_ - overlap_) + window_ + 2) / kModelFps;
}

size_t CaptureStream::frames_in() const { return frames_.size(); }

// Frames [resolved_, upto) take the landmarks of the nearest frame with a pose, the earlier on a tie
// (as batch capture does): from_before / from_after, -1 for none.
void CaptureStream::resolve(size_t upto, long from_before, long from_after) {
  constexpr uint32_t F = landmarks::kBodyLandmarks * landmarks::kLandmarkFeatures;
  for (size_t t = resolved_; t < upto; ++t) {
    const long from = capture_detail::nearest_source(long(t), from_before, from_after);
    frames_[t].features.resize(F);
    frames_[t].crop = capture_detail::landmark_input(frames_[size_t(from)].pose, frames_[t].features.data());
  }
  resolved_ = std::max(resolved_, upto);
}

// Ticks at the model's rate up to the latest resolved frame, each interpolated between the frames
// around it.
void CaptureStream::make_ticks() {
  if (resolved_ == 0) return;
  const size_t F = model_.video_config().input_floats();
  const double t0 = frames_[0].seconds, span = frames_[resolved_ - 1].seconds - t0;
  const auto end = frames_.begin() + long(resolved_);
  for (size_t k = ticks_.size() / F;; ++k) {
    if (double(k) > span * kModelFps + 1e-9) break;
    const double at = t0 + double(k) / kModelFps;
    // The last frame at or before the tick.
    const size_t a = size_t(std::upper_bound(frames_.begin(), end, at, [](double x, const Input& f) { return x < f.seconds; }) -
                            frames_.begin()) - 1;
    const size_t b = std::min(resolved_ - 1, a + 1);
    const float w = b == a ? 0.f : float((at - frames_[a].seconds) / (frames_[b].seconds - frames_[a].seconds));
    for (size_t i = 0; i < F; ++i) ticks_.push_back((1 - w) * frames_[a].features[i] + w * frames_[b].features[i]);
  }
}

void CaptureStream::run_window(uint32_t first, uint32_t length) {
  const size_t F = model_.video_config().input_floats();
  std::vector<float> rows =
      capture_detail::capture_window(model_, capture_detail::window_inputs(ticks_, F, first, length, window_), length, window_, up_, options_.mirror_average,
                                     options_.fit.iterations ? &options_.fit : nullptr);
  if (blend_->frames() < first + length) blend_->grow(first + length);
  blend_->add({first, length}, std::move(rows), overlap_, true);
}

// Frames from given_ on, up to the first whose ticks are not all below `final_ticks` (every resolved
// frame with `all`), from `blend`, finished as batch capture finishes its frames: in the fixed world
// when there is one, else in the one `up` gives (and then fixed, unless `provisional`).
std::vector<StreamFrame> CaptureStream::frames_from(const WindowBlender& blend, size_t final_ticks, bool all,
                                                    const geo::Vec& up, bool provisional) {
  const size_t n_ticks = ticks_.size() / model_.video_config().input_floats();
  if (n_ticks == 0) return {};
  const double t0 = frames_[0].seconds;
  struct Pick {
    size_t a, b;
    float w;
  };
  std::vector<Pick> picks;
  for (size_t i = given_; i < frames_.size() && i < resolved_; ++i) {
    const double p = std::min(double(n_ticks - 1), (frames_[i].seconds - t0) * kModelFps);
    const size_t a = size_t(p), b = std::min(n_ticks - 1, a + 1);
    if (!all && b >= final_ticks) break;
    picks.push_back({a, b, float(p - double(a))});
  }
  if (picks.empty()) return {};
  const size_t lo = picks.front().a, hi = picks.back().b;
  const std::vector<float> blended = blend.result(uint32_t(lo), uint32_t(hi - lo + 1));
  const uint32_t n = uint32_t(picks.size());
  std::vector<float> rows(size_t(n) * kWidth);
  for (uint32_t k = 0; k < n; ++k)
    for (uint32_t i = 0; i < kWidth; ++i)
      rows[size_t(k) * kWidth + i] = (1 - picks[k].w) * blended[(picks[k].a - lo) * kWidth + i] +
                                     picks[k].w * blended[(picks[k].b - lo) * kWidth + i];
  std::vector<float> betas = betas_;
  geo::Mat camera_from_world = camera_from_world_;
  if (!world_fixed_) {  // from what the windows so far say: later frames keep the same world and body
    betas = capture_detail::mean_betas(rows, n);
    camera_from_world = glm::transpose(upright_world(up));
    if (!provisional) {
      betas_ = betas, camera_from_world_ = camera_from_world;
      geo::to_rows(camera_from_world_, camera_rotation_.data());
      world_fixed_ = true;
    }
  }
  std::vector<CropWindow> crops;
  for (uint32_t k = 0; k < n; ++k) crops.push_back(frames_[given_ + k].crop);
  std::vector<float> features, cam, joints, joints_2d;
  capture_detail::finish_frames(model_, rows, n, betas.data(), camera_from_world, crops, features, cam, joints, joints_2d);
  std::vector<StreamFrame> out(n);
  for (uint32_t k = 0; k < n; ++k) {
    StreamFrame& f = out[k];
    const Input& in = frames_[given_ + k];
    f.index = given_ + k;
    f.seconds = in.seconds;
    f.found = in.pose.found;
    f.provisional = provisional;
    f.pose = in.pose;
    f.crop = in.crop;
    f.features.assign(features.begin() + size_t(k) * kMotionFeatures, features.begin() + size_t(k + 1) * kMotionFeatures);
    std::copy_n(&cam[size_t(k) * 3], 3, f.cam.begin());
    std::copy_n(&joints[size_t(k) * 72], 72, f.joints.begin());
    std::copy_n(&joints_2d[size_t(k) * 48], 48, f.joints_2d.begin());
  }
  if (!provisional) given_ += n;
  return out;
}

std::vector<StreamFrame> CaptureStream::give(size_t final_ticks, bool at_end) {
  // The world and the body are fixed once `settle_windows` windows are done: until then nothing is final.
  if (!world_fixed_ && !at_end && next_window_ < settle_windows_) return {};
  return frames_from(*blend_, final_ticks, at_end, up_, false);
}

std::vector<StreamFrame> CaptureStream::provisional() {
  const size_t N = ticks_.size() / model_.video_config().input_floats();
  if (finished_ || N == 0 || given_ >= resolved_) return {};
  // The blend so far and one more window, ending on the newest tick.
  WindowBlender blend = *blend_;
  geo::Vec up = up_;
  const uint32_t length = uint32_t(std::min<size_t>(window_, N)), first = uint32_t(N - length);
  const size_t F = model_.video_config().input_floats();
  std::vector<float> rows =
      capture_detail::capture_window(model_, capture_detail::window_inputs(ticks_, F, first, length, window_), length, window_, up, options_.mirror_average,
                                     options_.fit.iterations ? &options_.fit : nullptr);
  if (blend.frames() < N) blend.grow(uint32_t(N));
  blend.add({first, length}, std::move(rows), overlap_, true);
  return frames_from(blend, N, true, up, true);
}

std::vector<StreamFrame> CaptureStream::push(const cv::Mat& bgr, double seconds) {
  if (finished_) VMP_FAIL("live capture: a frame pushed after the stream was finished");
  if (bgr.empty() || bgr.type() != CV_8UC3) VMP_FAIL("live capture: frames must be 8-bit BGR images");
  if (frames_.empty() && width_ == 0) width_ = bgr.cols, height_ = bgr.rows;
  if (bgr.cols != width_ || bgr.rows != height_)
    VMP_FAIL("live capture: a frame of " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) + " in a stream of " +
             std::to_string(width_) + "x" + std::to_string(height_));
  if (!std::isfinite(seconds) || (!frames_.empty() && !(seconds > frames_.back().seconds))) {
    ++skipped_;
    return {};
  }
  const cv::Mat frame = bgr.isContinuous() ? bgr : bgr.clone();
  Input in;
  in.seconds = seconds;
  in.pose = tracker_->process(frame.data, uint32_t(frame.cols), uint32_t(frame.rows), seconds);
  frames_.push_back(std::move(in));
  const size_t idx = frames_.size() - 1;
  if (frames_[idx].pose.found) {
    resolve(idx + 1, last_found_, long(idx));
    last_found_ = long(idx);
  }
  make_ticks();
  const size_t N = ticks_.size() / model_.video_config().input_floats();
  const uint32_t step = window_ - overlap_;
  while (size_t(next_window_) * step + window_ < N) run_window(uint32_t(next_window_++ * step), window_);
  const size_t final_ticks = next_window_ == 0 ? 0 : std::min(size_t(next_window_) * step, N > window_ ? N - window_ : 0);
  return give(final_ticks, false);
}

std::vector<StreamFrame> CaptureStream::finish() {
  if (finished_) return {};
  finished_ = true;
  if (frames_.empty()) VMP_FAIL("live capture: the stream ended before its first frame");
  if (last_found_ < 0) VMP_FAIL("BlazePose found no person in any of the stream's " + std::to_string(frames_.size()) + " frames");
  resolve(frames_.size(), last_found_, -1);
  make_ticks();
  const size_t N = ticks_.size() / model_.video_config().input_floats();
  const std::vector<Window> plan = plan_windows(uint32_t(N), window_, overlap_);
  for (size_t k = next_window_; k < plan.size(); ++k) run_window(plan[k].first, plan[k].length);
  next_window_ = plan.size();
  return give(N, true);
}

}  // namespace vmp
