// SPDX-License-Identifier: MIT
// vmp landmarks VIDEO -o OUT.json: BlazePose GHUM on a video (or a folder of frames) on the engine,
// tracked as MediaPipe's pose solution tracks it: per frame the 33 landmarks in pixels (with
// visibility and presence) and the 33 world points in metres, optionally drawn over the video.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/error.h"
#include "vmp/capture/video_frames.h"
#include "vmp/cli/commands.h"
#include "vmp/cli/common.h"
#include "vmp/io/atomic_file.h"
#include "vmp/landmarks/pose_tracker.h"

namespace vmp::cli {

namespace {

// BlazePose's 33 body points, in the model's order.
const char* const kNames[landmarks::kBodyLandmarks] = {
    "nose",           "left_eye_inner", "left_eye",        "left_eye_outer",   "right_eye_inner", "right_eye",
    "right_eye_outer", "left_ear",      "right_ear",       "mouth_left",       "mouth_right",     "left_shoulder",
    "right_shoulder", "left_elbow",     "right_elbow",     "left_wrist",       "right_wrist",     "left_pinky",
    "right_pinky",    "left_index",     "right_index",     "left_thumb",       "right_thumb",     "left_hip",
    "right_hip",      "left_knee",      "right_knee",      "left_ankle",       "right_ankle",     "left_heel",
    "right_heel",     "left_foot_index", "right_foot_index"};

// The skeleton the overlay draws (BlazePose's topology).
const int kBones[][2] = {{0, 1},   {1, 2},   {2, 3},   {3, 7},   {0, 4},   {4, 5},   {5, 6},   {6, 8},   {9, 10},
                         {11, 12}, {11, 13}, {13, 15}, {15, 17}, {15, 19}, {15, 21}, {17, 19}, {12, 14}, {14, 16},
                         {16, 18}, {16, 20}, {16, 22}, {18, 20}, {11, 23}, {12, 24}, {23, 24}, {23, 25}, {25, 27},
                         {27, 29}, {29, 31}, {27, 31}, {24, 26}, {26, 28}, {28, 30}, {30, 32}, {28, 32}};

struct LandmarksArgs {
  CommonOptions common;
  std::string video, out, overlay, model = "full", detector;
  double fps = 25;
  size_t max_frames = 0;
  bool no_smooth = false, no_refine = false;
  bool mirrored_crop = false;
};

int run_landmarks(LandmarksArgs& a) {
  const std::string ext = ".json";
  if (a.out.size() <= ext.size() || a.out.compare(a.out.size() - ext.size(), ext.size(), ext) != 0)
    VMP_FAIL("the output '" + a.out + "' must end in .json");
  if (!a.overlay.empty() && !is_video_file_name(a.overlay))
    VMP_FAIL("the overlay '" + a.overlay + "' must end in .mp4, .m4v, .mov or .avi");
  landmarks::PoseTrackerOptions o = blazepose_options(a.model, a.detector);
  o.smooth = !a.no_smooth;
  o.refine_with_heatmap = !a.no_refine;
  o.average_mirrored_crop = a.mirrored_crop;
  FrameSource frames(a.video, a.fps);
  std::unique_ptr<engine::Device> device = open_device(a.common);
  landmarks::PoseTracker tracker(*device, o);
  std::unique_ptr<VideoSink> overlay;
  if (!a.overlay.empty()) overlay = std::make_unique<VideoSink>(a.overlay, frames.fps(), frames.width(), frames.height());

  nlohmann::json out;
  out["format"] = "vmp.landmarks/1";
  out["video"] = a.video;
  out["model"] = o.landmark_weights;
  out["fps"] = frames.fps();
  out["width"] = frames.width();
  out["height"] = frames.height();
  out["smoothing"] = o.smooth;
  out["names"] = std::vector<std::string>(std::begin(kNames), std::end(kNames));
  out["about"] = "landmarks: 33 x [x px, y px, z (px, x's scale, negative towards the camera), visibility, presence]; "
                 "world: 33 x [x, y, z] metres, hip-centred; region: [centre x, centre y, side] px and rotation (rad)";
  out["frames"] = nlohmann::json::array();
  ProgressLine progress(a.common.quiet);
  size_t index = 0, found = 0;
  double seconds_in_models = 0;
  for (cv::Mat frame; (a.max_frames == 0 || index < a.max_frames) && frames.read(frame); ++index) {
    const auto t0 = std::chrono::steady_clock::now();
    const landmarks::FramePose p =
        tracker.process(frame.data, uint32_t(frame.cols), uint32_t(frame.rows), double(index) / frames.fps());
    seconds_in_models += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    nlohmann::json f = {{"frame", index}, {"found", p.found}, {"pose_flag", p.pose_flag}, {"from_detector", p.from_detector}};
    if (p.found) {
      ++found;
      f["region"] = {p.region.cx, p.region.cy, p.region.size, p.region.rotation};
      nlohmann::json lm = nlohmann::json::array(), world = nlohmann::json::array();
      for (uint32_t j = 0; j < landmarks::kBodyLandmarks; ++j) {
        const landmarks::Landmark& l = p.landmarks[j];
        lm.push_back({l.x, l.y, l.z, l.visibility, l.presence});
        world.push_back({p.world[j * 3], p.world[j * 3 + 1], p.world[j * 3 + 2]});
      }
      f["landmarks"] = lm;
      f["world"] = world;
    }
    out["frames"].push_back(f);
    if (overlay) {
      if (p.found) {
        for (const auto& b : kBones) {
          const landmarks::Landmark &u = p.landmarks[size_t(b[0])], &v = p.landmarks[size_t(b[1])];
          if (u.visibility > 0.5f && v.visibility > 0.5f)
            cv::line(frame, {int(u.x), int(u.y)}, {int(v.x), int(v.y)}, cv::Scalar(255, 255, 255), 3, cv::LINE_AA);
        }
        for (uint32_t j = 0; j < landmarks::kBodyLandmarks; ++j)
          if (p.landmarks[j].visibility > 0.5f)
            cv::circle(frame, {int(p.landmarks[j].x), int(p.landmarks[j].y)}, 5,
                       j % 2 ? cv::Scalar(0, 128, 255) : cv::Scalar(255, 128, 0), cv::FILLED, cv::LINE_AA);
      }
      overlay->write(frame);
    }
    progress.update("landmarks", index + 1, a.max_frames ? std::min(a.max_frames, frames.frames_hint()) : frames.frames_hint());
  }
  progress.done();
  if (index == 0) VMP_FAIL(a.video + ": no frames");
  write_file_atomically(a.out, out.dump(1) + "\n");
  if (overlay) overlay->finish();
  check_validation(*device);
  std::printf("wrote %s: %zu frames, a pose in %zu, %.1f ms a frame in the models (%s)\n", a.out.c_str(), index, found,
              1e3 * seconds_in_models / double(index), a.model.c_str());
  if (!a.overlay.empty()) std::printf("wrote %s\n", a.overlay.c_str());
  return 0;
}

}  // namespace

Command add_landmarks(CLI::App& app) {
  auto a = std::make_shared<LandmarksArgs>();
  app.add_option("video", a->video, "a video file, or a folder of frames")->required();
  app.add_option("-o,--out", a->out, "the landmarks (.json: per frame 33 points in pixels and in metres)")->required();
  app.add_option("--model", a->model, "lite, full (default) or heavy, or a converted landmark model (.safetensors)");
  app.add_option("--detector", a->detector, "a converted person detector (default: the shipped one)");
  app.add_option("--overlay", a->overlay, "also write the video with the landmarks drawn on it (.mp4 or .avi)");
  app.add_option("--max-frames", a->max_frames, "stop after this many frames (default: all)");
  app.add_option("--fps", a->fps, "the frame rate of a folder of frames (a video has its own; default 25)");
  app.add_flag("--no-smooth", a->no_smooth, "every frame on its own: no one-euro smoothing of the points");
  app.add_flag("--no-refine", a->no_refine, "skip MediaPipe's heatmap refinement of the landmarks (faster)");
  app.add_flag("--mirrored-crop", a->mirrored_crop, "also run the landmark model on each crop mirrored left to right and "
                                                    "average the two (not MediaPipe's; twice the landmark model's work, "
                                                    "as vmp capture runs it)");
  add_common_options(app, a->common, false);
  return [a] { return run_landmarks(*a); };
}

}  // namespace vmp::cli
