// SPDX-License-Identifier: MIT
// vmp capture VIDEO|FRAME_DIR -o OUT/ [--overlay out.mp4]
// vmp capture --manifest LIST|FOLDER -o OUT/ [--shard I/N]: a corpus, one folder per video, resumable
#include <chrono>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "engine/error.h"
#include "vmp/capture/batch.h"
#include "vmp/capture/capture_pipeline.h"
#include "vmp/cli/capture_files.h"
#include "vmp/cli/commands.h"
#include "vmp/cli/common.h"
#include "vmp/io/atomic_file.h"
#include "vmp/motion/gltf.h"
#include "vmp/view/view_page.h"
#include "vmp/motion/smpl_bvh.h"
#include "vmp/version.h"

namespace vmp::cli {

namespace {

constexpr const char* kGltfName = "motion.glb";
constexpr const char* kViewName = "view.html";

// How the person was found, for the JSON and the summary line.
std::string person_source(const CaptureArgs& a, const VideoMotion& r) {
  if (!r.poses.empty()) return "BlazePose GHUM (" + a.landmark_model + "), tracked: the box around its 33 landmarks";
  if (!a.capture.boxes.empty()) return a.capture.boxes;
  return a.capture.silhouette ? "OpenCV HOG people detector, then the still-camera silhouette's box" : "OpenCV HOG people detector";
}

}  // namespace

nlohmann::json capture_json(const CaptureArgs& a, const std::string& input, const VideoMotion& r, const std::string& weights) {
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
          {"input", input},
          {"weights", weights},
          {"fps", r.motion.fps},
          {"frames", T},
          {"width", r.width},
          {"height", r.height},
          {"window", r.window},
          {"overlap", r.overlap},
          {"windows", r.windows},
          {"person_boxes", person_source(a, r)},
          {"silhouette_boxes", r.silhouette_boxes},
          {"frames_without_person", missing},
          {"joint_names", std::vector<std::string>(names.begin(), names.end())},
          {"units", "joints_3d: metres, SMPL frame (y up, root translation included); joints_2d, box, crop: frame pixels"},
          {"world", "y up; x the camera's right made level; z towards the camera (joints_3d, trans, motion files)"},
          {"camera_rotation", {{r.camera_rotation[0], r.camera_rotation[1], r.camera_rotation[2]},
                               {r.camera_rotation[3], r.camera_rotation[4], r.camera_rotation[5]},
                               {r.camera_rotation[6], r.camera_rotation[7], r.camera_rotation[8]}}},
          {"camera_model", "weak perspective [s, cx, cy]: x = s (X + cx), y = s (Y + cy) in crop coordinates [-1, 1], "
                           "X, Y, Z = camera_rotation (world -> camera: x right, y down, z forward) times the joint "
                           "without root translation; crop = [x0, y0, side] in pixels"},
          {"per_frame", frames}};
}

std::string size_of(const std::string& path) {
  std::error_code ec;
  const auto n = std::filesystem::file_size(path, ec);
  char buf[32];
  std::snprintf(buf, sizeof buf, n >= 1 << 20 ? "%.1f MiB" : "%.1f KiB", n >= 1 << 20 ? n / 1048576.0 : n / 1024.0);
  return buf;
}

std::vector<std::string> write_capture_files(Model& model, const CaptureArgs& a, const std::string& input, const VideoMotion& r,
                                             const std::string& weights, const std::string& out, const nlohmann::json& json_extra) {
  make_folder(out);
  std::vector<std::string> files;
  for (const std::string& f : capture_output_files()) files.push_back(join(out, f));
  save_motion_npz(files[0], r.motion);
  nlohmann::json doc = capture_json(a, input, r, weights);
  for (const auto& [key, value] : json_extra.items()) doc[key] = value;
  write_file_atomically(files[1], doc.dump(1) + "\n");
  write_smpl_bvh(files[2], r.motion, rest_joints_of(*model.body(), r.motion.betas), model.body()->arrays.parents);
  if (a.gltf) {
    files.push_back(join(out, kGltfName));
    write_gltf(files.back(), r.motion, *model.body());
  }
  if (a.html) {
    files.push_back(join(out, kViewName));
    ViewOptions view;
    view.title = std::filesystem::path(input).filename().string() + " (vmp capture)";
    write_view_page(files.back(), {{"captured", r.motion}}, nullptr, *model.body(), view);
  }
  return files;
}

namespace {

struct Captured {
  uint32_t frames = 0;
  double seconds = 0;
  std::vector<std::string> files;
};

// Captures `input` into folder `out`: motion.npz, motion.json, motion.bvh (and the overlay, when asked
// for), each written atomically, so a complete set means a finished video.
Captured capture_to_folder(Model& model, const CaptureArgs& a, const std::string& input, const std::string& out,
                           const std::string& overlay, const std::string& weights, ProgressLine& progress) {
  const auto start = std::chrono::steady_clock::now();
  CaptureOptions options = a.capture;
  if (model.video_config().kind == "landmarks") {
    options.blazepose = blazepose_options(a.landmark_model);
    options.blazepose.average_mirrored_crop = a.mirrored_crop;
  }
  options.progress = [&](const char* stage, size_t done, size_t total) { progress.update(stage, done, total); };
  const VideoMotion r = capture_video(model, input, options);
  progress.done();
  if (r.track.missing())
    std::fprintf(stderr, "vmp: %s: no person detected in %zu of %u frames (%s): their boxes are interpolated and marked "
                         "person_detected = false in the JSON\n",
                 input.c_str(), r.track.missing(), r.motion.frames, frame_ranges(r.track.found).c_str());
  if (r.poses.empty() && a.capture.boxes.empty() && r.track.missing() == r.motion.frames)
    std::fprintf(stderr, "vmp: %s: nobody was found in any frame: the whole frame's centre square was used\n", input.c_str());

  Captured c;
  c.files = write_capture_files(model, a, input, r, weights, out);
  if (!overlay.empty()) {
    write_overlay(input, r, model.body()->arrays.parents, overlay, options);
    progress.done();
    c.files.push_back(overlay);
  }
  c.frames = r.motion.frames;
  c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("captured %u frames (%dx%d, %.2f fps) in %zu windows of %u frames: %.1f s, %.2f frames/s\n", r.motion.frames,
              r.width, r.height, r.motion.fps, r.windows, r.window, c.seconds, r.motion.frames / c.seconds);
  if (!r.poses.empty())
    std::printf("person: BlazePose (%s) found a pose in %zu of %u frames\n", a.landmark_model.c_str(),
                r.motion.frames - r.track.missing(), r.motion.frames);
  else if (a.capture.boxes.empty())
    std::printf("person boxes: %zu frames from the still-camera silhouette, %zu from the HOG detector alone, %zu filled in\n",
                r.silhouette_boxes, r.motion.frames - r.silhouette_boxes - r.track.missing(), r.track.missing());
  return c;
}

}  // namespace

void print_weights_note(const std::string& weights) {
  std::printf("weights: %s\n", weights.c_str());
  if (weights.find("not trained") != std::string::npos)
    std::printf("NOTE: these weights are not trained, so the captured motion is not meaningful: it exercises the "
                "whole pipeline. Pass --model DIR for trained weights.\n");
}

std::unique_ptr<Model> open_capture_model(engine::Device& device, const CaptureArgs& a, std::string* weights) {
  auto model = open_model(device, a.common, weights, DefaultModel::capture);
  if (!model->has_stage("video_encoder") || !model->has_stage("motion_generator"))
    VMP_FAIL("capture needs the video encoder and the motion generator; '" + a.common.model + "' lacks one of them");
  if (model->video_config().kind == "landmarks" && a.capture.fit.iterations && model->fit_directions().empty())
    std::fprintf(stderr, "vmp: the model has no fit_directions.safetensors: --fit moves the latent along every one of "
                         "its %u axes, several times slower (vmp/reference/fit_directions.py writes the file; --fit 0 "
                         "turns the fit off)\n",
                 model->motion_config().d_model);
  return model;
}

namespace {

int run_capture(CaptureArgs& a) {
  auto device = open_device(a.common);
  std::string weights;
  auto model = open_capture_model(*device, a, &weights);
  check_output_folder(a.out);
  ProgressLine progress(a.common.quiet);
  const Captured c = capture_to_folder(*model, a, a.input, a.out, a.overlay, weights, progress);
  check_validation(*device);
  print_weights_note(weights);
  for (const std::string& p : c.files) std::printf("  wrote %s (%s)\n", p.c_str(), size_of(p).c_str());
  return 0;
}

// One worker of a batch: its shard of the manifest, one folder per video under a.out, videos whose
// outputs are complete skipped, a failing video reported and passed over, and OUT/summary-I-of-N.json
// rewritten (atomically) after every video. Exit status 1 when any video failed.
int run_batch(CaptureArgs& a) {
  if (!a.input.empty()) VMP_FAIL("give either a video or --manifest, not both");
  if (!a.capture.boxes.empty()) VMP_FAIL("--boxes holds one video's boxes; it cannot go with --manifest");
  if (a.overlay.find('/') != std::string::npos)
    VMP_FAIL("with --manifest, --overlay is a file name written in each video's folder (e.g. overlay.mp4), not a path");
  const std::vector<std::string> entries = read_manifest(a.manifest);
  const Shard shard = a.shard.empty() ? shard_from_environment() : parse_shard(a.shard);
  const std::vector<size_t> mine = shard_entries(entries.size(), shard);
  check_output_folder(a.out);
  const std::string tag = std::to_string(shard.index) + "-of-" + std::to_string(shard.count);
  const std::string summary_path = join(a.out, "summary-" + tag + ".json");
  std::printf("batch: %zu of the manifest's %zu videos (shard %u/%u) into %s\n", mine.size(), entries.size(),
              shard.index, shard.count, a.out.c_str());

  // The device and model open with the first video that needs capturing: a rerun over a finished
  // shard loads nothing.
  std::unique_ptr<engine::Device> device;
  std::unique_ptr<Model> model;
  std::string weights = "(not loaded: every video was complete)";
  const auto ready_model = [&]() -> Model& {
    if (!model) {
      device = open_device(a.common);
      model = open_capture_model(*device, a, &weights);
    }
    return *model;
  };
  if (!a.common.model.empty()) ready_model();  // a bad --model folder is an error before any work
  make_folder(a.out);
  ProgressLine progress(a.common.quiet);
  const auto graphs = [&] { return model ? model->compiled_stage_count() : size_t(0); };
  nlohmann::json videos = nlohmann::json::array();
  size_t captured = 0, skipped = 0, failed = 0;
  uint64_t frames = 0;
  double seconds = 0;
  const auto write_summary = [&] {
    const nlohmann::json j = {{"format", "vmp capture batch 1"},
                              {"vmp_version", VMP_VERSION_STRING},
                              {"manifest", a.manifest},
                              {"shard", {shard.index, shard.count}},
                              {"weights", weights},
                              {"videos_in_shard", mine.size()},
                              {"captured", captured},
                              {"skipped_complete", skipped},
                              {"failed", failed},
                              {"frames_captured", frames},
                              {"capture_seconds", seconds},
                              {"graphs_compiled", graphs()},
                              {"videos", videos}};
    write_file_atomically(summary_path, j.dump(1) + "\n");
  };
  std::vector<std::string> optional_outputs;  // what a finished folder holds beyond the usual three
  if (!a.overlay.empty()) optional_outputs.push_back(a.overlay);
  if (a.gltf) optional_outputs.push_back(kGltfName);
  if (a.html) optional_outputs.push_back(kViewName);
  write_summary();  // from the start, so a long shard can be watched
  for (size_t k = 0; k < mine.size(); ++k) {
    const std::string& input = entries[mine[k]];
    const std::string dir = join(a.out, output_folder_name(input));
    const std::string overlay = a.overlay.empty() ? "" : join(dir, a.overlay);
    nlohmann::json v = {{"input", input}, {"output", dir}};
    std::printf("[%zu/%zu] %s -> %s: ", k + 1, mine.size(), input.c_str(), dir.c_str());
    std::fflush(stdout);
    if (capture_outputs_complete(dir, optional_outputs)) {
      std::printf("outputs complete, skipped\n");
      v["status"] = "complete";
      ++skipped;
    } else {
      Model& m = ready_model();  // outside the try: a missing device or model is no video's fault
      try {
        const Captured c = capture_to_folder(m, a, input, dir, overlay, weights, progress);
        v["status"] = "captured";
        v["frames"] = c.frames;
        v["seconds"] = c.seconds;
        ++captured;
        frames += c.frames;
        seconds += c.seconds;
      } catch (const engine::Error& e) {
        if (e.device_lost()) throw;  // not this video's fault: nothing after it could run either
        progress.done();
        std::printf("FAILED: %s\n", e.what());
        v["status"] = "failed";
        v["error"] = e.what();
        ++failed;
      }
    }
    videos.push_back(v);
    write_summary();
  }
  if (device) check_validation(*device);
  if (model) print_weights_note(weights);
  std::printf("batch %s: %zu captured (%llu frames, %.1f s, %.2f frames/s), %zu already complete, %zu failed; "
              "%zu graphs compiled; summary %s\n",
              tag.c_str(), captured, static_cast<unsigned long long>(frames), seconds, seconds > 0 ? frames / seconds : 0.0,
              skipped, failed, graphs(), summary_path.c_str());
  return failed ? 1 : 0;
}

}  // namespace

Command add_capture(CLI::App& app) {
  auto a = std::make_shared<CaptureArgs>();
  app.add_option("input", a->input, "a video file (any format OpenCV/FFmpeg decodes) or a folder of frames (.png/.jpg)");
  app.add_option("-o,--out", a->out,
                 "output folder: motion.npz (AMASS-style), motion.json, motion.bvh; with --manifest, one folder per "
                 "video in it (<name>-<hash of the path>) and summary-I-of-N.json")
      ->capture_default_str();
  app.add_option("--overlay", a->overlay,
                 "also write the frames with the projected skeleton to this video (.mp4 or .avi); with --manifest, "
                 "a file name written in each video's folder");
  app.add_flag("--gltf", a->gltf,
               "also write motion.glb: glTF 2.0, the body mesh skinned to the SMPL skeleton with the motion as its "
               "animation (three.js, Blender, game engines)");
  app.add_flag("--html", a->html,
               "also write view.html: a page that plays the captured motion on the body in a browser, offline");
  app.add_option("--manifest", a->manifest,
                 "capture many videos: a file listing one path per line (relative to the file; '#' comments), or "
                 "a folder of videos. Videos whose outputs are complete are skipped, so a rerun resumes; a video "
                 "that fails is reported in the summary and the batch goes on (exit status 1 at the end)");
  app.add_option("--shard", a->shard,
                 "with --manifest: take every N-th video starting at I (I/N, 0 <= I < N), for N workers that share "
                 "nothing; default: the Slurm array task (SLURM_ARRAY_TASK_ID of SLURM_ARRAY_TASK_COUNT), else all");
  app.add_option("--boxes", a->capture.boxes, "image models: person boxes instead of the HOG detector: a JSON list, per frame "
                                              "[x, y, w, h] or null");
  app.add_option("--landmarks", a->landmark_model, "the landmark capture model's BlazePose: lite, full (what it was trained "
                                                   "on), heavy or a converted file")->capture_default_str();
  app.add_flag_callback("--no-mirrored-crop", [a] { a->mirrored_crop = false; },
                        "landmark lifter: run BlazePose once a frame, as MediaPipe does, not also on the crop mirrored "
                        "left to right with the two averaged (the landmark model's work halved; on held-out renders "
                        "7.8 mm further from the truth)");
  app.add_flag_callback("--no-mirror-average", [a] { a->capture.mirror_average = false; },
                        "landmark lifter: run each window once, not also on its mirror image with the two motions averaged "
                        "(half the lifter's work; 4-5 mm further from the truth on held-out renders)");
  app.add_option("--fit", a->capture.fit.iterations,
                 "landmark lifter: fit each window's latent, clip rotation and camera to BlazePose's image points under "
                 "the prior, this many Gauss-Newton steps along the model's principal latent directions (0: off: "
                 "10 mm further from the truth on held-out renders, about a quarter less time)")->capture_default_str();
  app.add_flag_callback("--no-silhouette", [a] { a->capture.silhouette = false; },
               "boxes from the HOG detector alone: without this, where the camera holds still the box is the person's "
               "silhouette against the video's median background (the detector's box, or the previous one, picks it)");
  app.add_option("--window", a->capture.window, "frames per window (default: the video encoder's max_frames)");
  app.add_option("--overlap", a->capture.overlap, "frames shared by neighbouring windows (default: a quarter of the window)");
  app.add_option("--context", a->capture.context, "crop side / the person box's longer side")->capture_default_str();
  app.add_option("--fps", a->capture.folder_fps, "frame rate of a folder of frames, or of raw frames on standard input "
                                                 "with --live -")->capture_default_str();
  app.add_flag("--live", a->live,
               "live capture: INPUT is a stream read frame by frame: '-' (raw BGR24 frames on standard input, "
               "with --size and --fps, e.g. from ffmpeg -f rawvideo -pix_fmt bgr24 -), a V4L2 camera (/dev/video0), "
               "a stream URL or a video file OpenCV opens. Motion comes out while it plays (the landmark lifter "
               "only); the files are rewritten every --flush seconds and on Ctrl-C, always complete");
  app.add_option("--size", a->size, "with --live -: the raw frames' size, WIDTHxHEIGHT");
  app.add_option("--flush", a->flush_s, "with --live: seconds between rewrites of the output files (at least ten times what the last rewrite took)")->capture_default_str();
  app.add_flag("--provisional", a->provisional,
               "with --live: low latency: each rewrite also holds the frames not final yet, posed from the windows so "
               "far and one ending on the newest frame (motion.json's live.final_frames says where they start); "
               "costs one more window a rewrite");
  add_common_options(app, a->common, true);
  return [a] {
    if (a->html) require_view_page();
    if (a->live) {
      if (!a->manifest.empty()) VMP_FAIL("--live captures one stream; it cannot go with --manifest");
      return run_live(*a);
    }
    if (!a->size.empty()) VMP_FAIL("--size gives the size of raw frames on standard input: it needs --live -");
    if (!a->manifest.empty()) return run_batch(*a);
    if (a->input.empty()) VMP_FAIL("capture needs a video (or a folder of frames), or --manifest; see vmp capture --help");
    if (!a->shard.empty()) VMP_FAIL("--shard splits a --manifest between workers; it needs --manifest");
    return run_capture(*a);
  };
}

}  // namespace vmp::cli
