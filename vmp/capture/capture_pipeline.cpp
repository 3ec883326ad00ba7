// SPDX-License-Identifier: MIT
#include "vmp/capture/capture_pipeline.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <opencv2/imgproc.hpp>

#include "engine/error.h"
#include "vmp/capture/capture_detail.h"
#include "vmp/capture/foreground.h"
#include "vmp/capture/video_frames.h"
#include "vmp/landmarks/landmark_features.h"
#include "vmp/math/rotations.h"
#include "vmp/motion/clips.h"
#include "vmp/motion/clip_windows.h"

namespace vmp {

namespace {

using capture_detail::kModelFps;
using capture_detail::resample_rows;

void report(const CaptureOptions& o, const char* stage, size_t done, size_t total) {
  if (o.progress) o.progress(stage, done, total);
}

}  // namespace

geo::Mat upright_world(const geo::Vec& up_in_camera) {
  // Level camera (or no estimate): the prior's y-up frame seen from the front, the camera's y down.
  const geo::Vec y = glm::length(up_in_camera) > 1e-6 ? glm::normalize(up_in_camera) : geo::Vec(0, -1, 0);
  geo::Vec x = geo::Vec(1, 0, 0) - y.x * y;
  // Looking straight up or down: the camera's right is the vertical; its down gives the level axis.
  if (glm::length(x) < 1e-3) x = glm::cross(y, geo::Vec(0, 1, 0));
  x = glm::normalize(x);
  return geo::rows(x, y, glm::cross(x, y));
}

void project_joints(const float* X, const float* cam, const CropWindow& c, float* out) {
  for (int j = 0; j < 24; ++j) {
    const float u = cam[0] * (X[3 * j] + cam[1]), v = cam[0] * (X[3 * j + 1] + cam[2]);
    out[2 * j] = c.x0 + (u + 1) / 2 * c.side;
    out[2 * j + 1] = c.y0 + (v + 1) / 2 * c.side;
  }
}

namespace {

using capture_detail::capture_window;
using capture_detail::kWidth;

// The windows through the video encoder and the generator, blended in the camera frame: [T, kWidth] rows
// (the motion features and the camera), and the prior's up in the camera frame summed over the windows.
// `inputs(first, count, dst)` writes the encoder's input of frames first .. first + count - 1; it is
// called with increasing `first`.
std::vector<float> blend_windows(Model& model, VideoMotion& r, uint32_t T, const CaptureOptions& o,
                                 const std::function<void(uint32_t, uint32_t, float*)>& inputs, geo::Vec& up) {
  const uint32_t W = r.window, overlap = r.overlap;
  const std::vector<Window> windows = plan_windows(T, W, overlap);
  r.windows = windows.size();
  const size_t frame_floats = model.video_config().input_floats();
  const bool mirror = o.mirror_average && model.video_config().kind == "landmarks";
  const ImagePointFitOptions* fit = o.fit.iterations && model.video_config().kind == "landmarks" ? &o.fit : nullptr;
  WindowBlender blend(T, kWidth, 0);
  up = geo::Vec(0.0);
  report(o, "capture", 0, T);
  for (const Window& w : windows) {
    std::vector<float> images(size_t(W) * frame_floats, 0.f);
    inputs(w.first, w.length, images.data());
    std::vector<float> rows = capture_window(model, images, w.length, W, up, mirror, fit);
    blend.add(w, std::move(rows), overlap, true);
    report(o, "capture", w.first + w.length, T);
  }
  return blend.result();
}

// Blended rows [T, kWidth] at the video's rate -> r's features, camera, upright motion, posed and
// projected joints (r's crops must be set).
void finish_capture(Model& model, VideoMotion& r, const std::vector<float>& all, uint32_t T, double fps, const geo::Vec& up) {
  // Blended betas differ slightly between frames: one body for the whole video.
  const std::vector<float> betas = capture_detail::mean_betas(all, T);
  // The files get an upright motion: in the world of upright_world(up), not the camera's.
  const geo::Mat camera_from_world = glm::transpose(upright_world(up));
  geo::to_rows(camera_from_world, r.camera_rotation.data());
  capture_detail::finish_frames(model, all, T, betas.data(), camera_from_world, r.crops, r.features, r.cam, r.joints,
                                r.joints_2d);
  r.motion = motion_from_features(r.features, T, fps);
}

// BlazePose on every frame (tracked, smoothed), the landmark features and the landmarks' box per frame;
// frames without a pose take the nearest frame's (said in r.track.found).
std::vector<float> track_landmarks(Model& model, FrameSource& src, const CaptureOptions& o, VideoMotion& r) {
  landmarks::PoseTracker tracker(model.device(), o.blazepose);
  cv::Mat frame;
  report(o, "landmarks", 0, src.frames_hint());
  while (src.read(frame)) {
    r.poses.push_back(tracker.process(frame.data, uint32_t(frame.cols), uint32_t(frame.rows), double(r.poses.size()) / src.fps()));
    report(o, "landmarks", r.poses.size(), src.frames_hint());
  }
  const size_t T = r.poses.size();
  if (T == 0) VMP_FAIL("'" + src.path() + "' has no frames");
  // Each frame's source of landmarks: its own, else the nearest frame with a pose.
  std::vector<long> before(T, -1), after(T, -1);
  for (size_t t = 0; t < T; ++t) before[t] = r.poses[t].found ? long(t) : t ? before[t - 1] : -1;
  for (size_t t = T; t-- > 0;) after[t] = r.poses[t].found ? long(t) : t + 1 < T ? after[t + 1] : -1;
  if (before[T - 1] < 0) VMP_FAIL("BlazePose found no person in any frame of '" + src.path() + "'");
  constexpr uint32_t F = landmarks::kBodyLandmarks * landmarks::kLandmarkFeatures;
  std::vector<float> features(T * F);
  for (size_t t = 0; t < T; ++t) {
    const long from = capture_detail::nearest_source(long(t), before[t], after[t]);
    const CropWindow& crop = r.crops.emplace_back(capture_detail::landmark_input(r.poses[size_t(from)], &features[t * F]));
    r.track.boxes.push_back({crop.x0, crop.y0, crop.side, crop.side});
    r.track.found.push_back(r.poses[t].found);
  }
  return features;
}

}  // namespace

VideoMotion capture_video(Model& model, const std::string& input, const CaptureOptions& o) {
  FrameSource src(input, o.folder_fps);
  return capture_video(model, src, o);
}

VideoMotion capture_video(Model& model, FrameSource& src, const CaptureOptions& o,
                          const std::vector<std::optional<Box>>& given_boxes) {
  const std::string& input = src.path();
  const VideoEncoderConfig& vc = model.video_config();
  const capture_detail::WindowSizes sizes = capture_detail::window_sizes(o, vc);
  const uint32_t W = sizes.window, overlap = sizes.overlap;

  VideoMotion r;
  r.width = src.width(), r.height = src.height();
  r.window = W, r.overlap = overlap;
  if (vc.kind == "landmarks") {
    if (!given_boxes.empty() || !o.boxes.empty())
      VMP_FAIL("person boxes are for the image capture models: the landmark model finds the person itself (BlazePose)");
    capture_detail::check_lifter_landmarks(vc);
    // The lifter and the prior run at the prior's rate: the landmark tracks resampled to it, the motion back.
    const size_t F = vc.input_floats();
    const std::vector<float> features = resample_rows(track_landmarks(model, src, o, r), F, src.fps(), kModelFps);
    const uint32_t T = uint32_t(r.poses.size());
    const uint32_t Tm = uint32_t(features.size() / F);
    geo::Vec up;
    const std::vector<float> rows = blend_windows(model, r, Tm, o, [&](uint32_t first, uint32_t count, float* dst) {
      std::copy_n(features.begin() + size_t(first) * F, size_t(count) * F, dst);
    }, up);
    finish_capture(model, r, resample_rows(rows, kWidth, kModelFps, src.fps(), T), T, src.fps(), up);
    return r;
  }

  // Pass 1: count the frames and find the person in each; then, where the camera holds still, their
  // silhouette's box (vmp/capture/foreground.h), which covers the whole body where the people
  // detector finds only part of it, or nothing.
  std::vector<std::optional<Box>> raw;
  cv::Mat frame;
  const bool detecting = o.boxes.empty() && given_boxes.empty();
  {
    std::optional<PersonDetector> detector;
    std::optional<StillBackground> still;
    if (detecting) detector.emplace(), still.emplace(r.width, r.height);
    std::optional<Box> previous;
    report(o, detecting ? "detect" : "count", 0, src.frames_hint());
    while (src.read(frame)) {
      if (detector) {
        still->offer(frame, raw.size());
        raw.push_back(detector->detect(frame, previous));
        if (raw.back()) previous = raw.back();
      }
      report(o, detecting ? "detect" : "count", raw.size() + (detector ? 0 : 1), src.frames_hint());
      if (!detector) raw.emplace_back();
    }
    if (still && o.silhouette) {
      still->finish();
      if (still->ready()) {
        src.rewind();
        previous.reset();
        for (size_t t = 0; t < raw.size() && src.read(frame); ++t) {
          const std::optional<Box> body = still->box(frame, raw[t] ? raw[t] : previous);
          if (body) raw[t] = body, ++r.silhouette_boxes;
          if (raw[t]) previous = raw[t];
        }
      }
    }
  }
  const uint32_t T = uint32_t(raw.size());
  if (T == 0) VMP_FAIL("'" + input + "' has no frames");
  if (!given_boxes.empty()) {
    if (given_boxes.size() != T)
      VMP_FAIL(std::to_string(given_boxes.size()) + " person boxes were given for " + std::to_string(T) + " frames");
    raw = given_boxes;
  } else if (!o.boxes.empty()) {
    raw = load_boxes_json(o.boxes, T);
  }
  // Nobody anywhere: the centred square of the whole frame, so that the run still gives a result.
  const float side = float(std::min(r.width, r.height)) / o.context;
  const Box whole{(r.width - side) / 2, (r.height - side) / 2, side, side};
  r.track = fill_and_smooth(raw, o.smooth_radius, whole);
  for (const Box& b : r.track.boxes) r.crops.push_back(crop_window(b, o.context));

  // Pass 2: crops, window by window; only the frames a later window still needs are kept.
  const int S = int(vc.image);
  const size_t frame_floats = size_t(S) * S * 3;
  std::map<uint32_t, std::vector<float>> crops;
  uint32_t decoded = 0;
  src.rewind();
  geo::Vec up;
  const std::vector<float> rows = blend_windows(model, r, T, o, [&](uint32_t first, uint32_t count, float* dst) {
    while (decoded < first + count) {
      if (!src.read(frame)) VMP_FAIL("'" + input + "' ended early on the second read (frame " + std::to_string(decoded) + ")");
      append_crop(frame, r.crops[decoded], S, crops[decoded]);
      ++decoded;
    }
    for (auto it = crops.begin(); it != crops.end() && it->first < first;) it = crops.erase(it);
    for (uint32_t t = 0; t < count; ++t) std::copy(crops[first + t].begin(), crops[first + t].end(), dst + t * frame_floats);
  }, up);
  finish_capture(model, r, rows, T, src.fps(), up);
  return r;
}

void write_overlay(const std::string& input, const VideoMotion& r, const std::vector<int32_t>& parents,
                   const std::string& out, const CaptureOptions& o) {
  FrameSource src(input, o.folder_fps);
  VideoSink sink(out, src.fps(), src.width(), src.height());
  cv::Mat frame;
  const size_t T = r.track.boxes.size();
  report(o, "overlay", 0, T);
  const int thick = std::max(1, std::min(src.width(), src.height()) / 240);
  for (size_t t = 0; t < T && src.read(frame); ++t) {
    const Box& b = r.track.boxes[t];
    const cv::Scalar box_colour = r.track.found[t] ? cv::Scalar(80, 200, 80) : cv::Scalar(60, 60, 220);
    cv::rectangle(frame, cv::Rect(int(b.x), int(b.y), int(b.w), int(b.h)), box_colour, thick);
    if (!r.track.found[t])
      cv::putText(frame, r.poses.empty() ? "no person detected: box interpolated" : "no pose found: the nearest frame's landmarks",
                  cv::Point(8, 24), cv::FONT_HERSHEY_SIMPLEX, 0.6, box_colour, 2);
    // BlazePose's own points (the landmark model's input), small and grey under the captured skeleton.
    if (t < r.poses.size() && r.poses[t].found)
      for (uint32_t j = 0; j < landmarks::kBodyLandmarks; ++j)
        cv::circle(frame, cv::Point2f(r.poses[t].landmarks[j].x, r.poses[t].landmarks[j].y), thick + 1,
                   cv::Scalar(150, 150, 150), -1, cv::LINE_AA);
    const float* p = &r.joints_2d[t * 48];
    for (int j = 1; j < 24; ++j) {
      const int q = parents[j];
      // The body's left side blue, its right red, the spine and head yellow.
      static const int side[24] = {0, 1, 2, 0, 1, 2, 0, 1, 2, 0, 1, 2, 0, 1, 2, 0, 1, 2, 1, 2, 1, 2, 1, 2};
      const cv::Scalar c = side[j] == 1 ? cv::Scalar(230, 120, 40) : side[j] == 2 ? cv::Scalar(40, 60, 230) : cv::Scalar(40, 220, 230);
      cv::line(frame, cv::Point2f(p[2 * q], p[2 * q + 1]), cv::Point2f(p[2 * j], p[2 * j + 1]), c, thick + 1, cv::LINE_AA);
    }
    for (int j = 0; j < 24; ++j) cv::circle(frame, cv::Point2f(p[2 * j], p[2 * j + 1]), thick + 2, cv::Scalar(255, 255, 255), -1, cv::LINE_AA);
    sink.write(frame);
    report(o, "overlay", t + 1, T);
  }
  sink.finish();
}

}  // namespace vmp
