// SPDX-License-Identifier: MIT
// vmp capture VIDEO|FRAME_DIR -o OUT/ [--overlay out.mp4]
#include <chrono>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "engine/error.h"
#include "vmp/capture/capture_pipeline.h"
#include "vmp/cli/commands.h"
#include "vmp/cli/common.h"
#include "vmp/io/atomic_file.h"
#include "vmp/motion/smpl_bvh.h"
#include "vmp/version.h"

namespace vmp::cli {

namespace {

struct CaptureArgs {
  CommonOptions common;
  std::string input, out = "capture", overlay;
  CaptureOptions capture;
};

nlohmann::json capture_json(const CaptureArgs& a, const VideoMotion& r, const std::string& weights) {
  using nlohmann::json;
  json frames = json::array();
  const uint32_t T = r.motion.frames;
  for (uint32_t t = 0; t < T; ++t) {
    json j3 = json::array(), j2 = json::array();
    for (int j = 0; j < 24; ++j) {
      const float* p = &r.joints[size_t(t) * 72 + 3 * j];
      j3.push_back({p[0], p[1], p[2]});
      j2.push_back({r.joints_2d[size_t(t) * 48 + 2 * j], r.joints_2d[size_t(t) * 48 + 2 * j + 1]});
    }
    const Box& b = r.track.boxes[t];
    const CropWindow& c = r.crops[t];
    frames.push_back({{"frame", t},
                      {"time_s", t / r.motion.fps},
                      {"person_detected", bool(r.track.found[t])},
                      {"box", {b.x, b.y, b.w, b.h}},
                      {"crop", {c.x0, c.y0, c.side}},
                      {"camera", {r.cam[3 * t], r.cam[3 * t + 1], r.cam[3 * t + 2]}},
                      {"trans", {r.motion.trans[3 * t], r.motion.trans[3 * t + 1], r.motion.trans[3 * t + 2]}},
                      {"joints_3d", j3},
                      {"joints_2d", j2}});
  }
  json missing = json::array();
  for (uint32_t t = 0; t < T; ++t)
    if (!r.track.found[t]) missing.push_back(t);
  const auto& names = smpl_joint_names();
  return {{"format", "vmp capture 1"},
          {"vmp_version", VMP_VERSION_STRING},
          {"input", a.input},
          {"weights", weights},
          {"fps", r.motion.fps},
          {"frames", T},
          {"width", r.width},
          {"height", r.height},
          {"window", r.window},
          {"overlap", r.overlap},
          {"windows", r.windows},
          {"person_boxes", a.capture.boxes.empty() ? "OpenCV HOG people detector" : a.capture.boxes},
          {"frames_without_person", missing},
          {"joint_names", std::vector<std::string>(names.begin(), names.end())},
          {"units", "joints_3d: metres, SMPL frame (y up, root translation included); joints_2d, box, crop: frame pixels"},
          {"camera_model", "weak perspective [s, cx, cy]: x = s (X + cx), y = s (Y + cy) in crop coordinates [-1, 1], "
                           "X, Y of the joints without root translation; crop = [x0, y0, side] in pixels"},
          {"per_frame", frames}};
}

std::string size_of(const std::string& path) {
  std::error_code ec;
  const auto n = std::filesystem::file_size(path, ec);
  char buf[32];
  std::snprintf(buf, sizeof buf, n >= 1 << 20 ? "%.1f MiB" : "%.1f KiB", n >= 1 << 20 ? n / 1048576.0 : n / 1024.0);
  return buf;
}

int run_capture(CaptureArgs& a) {
  const auto start = std::chrono::steady_clock::now();
  auto device = open_device(a.common);
  std::string weights;
  auto model = open_model(*device, a.common, &weights);
  if (!model->has_stage("video_encoder") || !model->has_stage("motion_generator"))
    VMP_FAIL("capture needs the video encoder and the motion generator; '" + a.common.model + "' lacks one of them");
  check_output_folder(a.out);
  ProgressLine progress(a.common.quiet);
  a.capture.progress = [&](const char* stage, size_t done, size_t total) { progress.update(stage, done, total); };
  const VideoMotion r = capture_video(*model, a.input, a.capture);
  progress.done();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (r.track.missing())
    std::fprintf(stderr, "vmp: no person detected in %zu of %u frames (%s): their boxes are interpolated and marked "
                         "person_detected = false in the JSON\n",
                 r.track.missing(), r.motion.frames, frame_ranges(r.track.found).c_str());
  if (a.capture.boxes.empty() && r.track.missing() == r.motion.frames)
    std::fprintf(stderr, "vmp: nobody was found in any frame: the whole frame's centre square was used\n");

  make_folder(a.out);
  const std::string npz = join(a.out, "motion.npz"), json = join(a.out, "motion.json"), bvh = join(a.out, "motion.bvh");
  save_motion_npz(npz, r.motion);
  write_file_atomically(json, capture_json(a, r, weights).dump(1) + "\n");
  write_smpl_bvh(bvh, r.motion, rest_joints_of(*model->body(), r.motion.betas), model->body()->arrays.parents);
  if (!a.overlay.empty()) {
    write_overlay(a.input, r, model->body()->arrays.parents, a.overlay, a.capture);
    progress.done();
  }
  check_validation(*device);
  std::printf("captured %u frames (%dx%d, %.2f fps) in %zu windows of %u frames: %.1f s, %.2f frames/s\n", r.motion.frames,
              r.width, r.height, r.motion.fps, r.windows, r.window, seconds, r.motion.frames / seconds);
  std::printf("weights: %s\n", weights.c_str());
  if (weights.find("not trained") != std::string::npos)
    std::printf("NOTE: these weights are not trained, so the captured motion is not meaningful: it exercises the "
                "whole pipeline. Pass --model DIR for trained weights.\n");
  for (const std::string& p : {npz, json, bvh})
    std::printf("  wrote %s (%s)\n", p.c_str(), size_of(p).c_str());
  if (!a.overlay.empty()) std::printf("  wrote %s (%s)\n", a.overlay.c_str(), size_of(a.overlay).c_str());
  return 0;
}

}  // namespace

Command add_capture(CLI::App& app) {
  auto a = std::make_shared<CaptureArgs>();
  app.add_option("input", a->input, "a video file (any format OpenCV/FFmpeg decodes) or a folder of frames (.png/.jpg)")->required();
  app.add_option("-o,--out", a->out, "output folder: motion.npz (AMASS-style), motion.json, motion.bvh")->capture_default_str();
  app.add_option("--overlay", a->overlay, "also write the frames with the projected skeleton to this video (.mp4 or .avi)");
  app.add_option("--boxes", a->capture.boxes, "person boxes instead of the HOG detector: a JSON list, per frame [x, y, w, h] or null");
  app.add_option("--window", a->capture.window, "frames per window (default: the video encoder's max_frames)");
  app.add_option("--overlap", a->capture.overlap, "frames shared by neighbouring windows (default: a quarter of the window)");
  app.add_option("--context", a->capture.context, "crop side / the person box's longer side")->capture_default_str();
  app.add_option("--fps", a->capture.folder_fps, "frame rate of a folder of frames")->capture_default_str();
  add_common_options(app, a->common, true);
  return [a] { return run_capture(*a); };
}

}  // namespace vmp::cli
