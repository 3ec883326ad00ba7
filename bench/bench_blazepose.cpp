// SPDX-License-Identifier: MIT
// BlazePose GHUM on the engine: the landmark models (lite and full, the landmark, world and flag
// heads, as the lifter reads them) at batch 1 and 4, the person detector, and the whole tracker on
// the bundled real clip (detector, crops, landmarks with the heatmap head and refinement, smoothing)
// in frames/s. Each landmark entry is verified first against the original TFLite runtime's goldens
// (tests/data/blazepose). Its peer: that runtime (@tensorflow/tfjs-tflite's WASM build with XNNPACK,
// in Node, one thread: its Node build has no threads without web workers), run on the same crops
// when Node and vmp/landmarks/upstream's packages are there. Then the whole default capture on that clip.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "bench/entries.h"
#include "bench/model_weights.h"
#include "bench/shipped_capture.h"
#include "vmp/landmarks/landmark_model.h"
#include "vmp/capture/capture_pipeline.h"
#include "vmp/landmarks/pose_tracker.h"

namespace bench {

void capture_entries(Session& session);

namespace {

namespace fs = std::filesystem;
const std::string kSource = VMP_SOURCE_DIR;

std::vector<float> crop_floats(const std::string& path) {
  cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR), rgb;
  if (bgr.empty()) return {};
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  std::vector<float> v(size_t(rgb.total()) * 3);
  for (size_t i = 0; i < v.size(); ++i) v[i] = rgb.data[i] / 255.f;
  return v;
}

// The original runtime's median ms per crop (Node, one thread), or 0 when it cannot run here.
double tflite_peer_ms(const std::string& model, const std::vector<float>& crop, int repeat) {
  const std::string modules = kSource + "/vmp/landmarks/upstream/node_modules";
  const std::string tflite = modules + "/@mediapipe/pose/pose_landmark_" + model + ".tflite";
  if (!fs::exists(tflite) || std::system("node --version > /dev/null 2>&1") != 0) return 0;
  const fs::path dir = fs::temp_directory_path() / "vmp_bench_tflite";
  fs::create_directories(dir);
  const fs::path in = dir / "crop.f32", out = dir / "out.json";
  std::ofstream(in, std::ios::binary).write(reinterpret_cast<const char*>(crop.data()), std::streamsize(crop.size() * 4));
  // The first input warms the runtime up; the mean of the rest is what it takes.
  std::string cmd = "node " + kSource + "/tests/blazepose/run_tflite.js " + modules + " " + tflite;
  for (int i = 0; i < repeat + 1; ++i) cmd += " " + in.string();
  cmd += " > " + out.string() + " 2> /dev/null";
  if (std::system(cmd.c_str()) != 0) return 0;
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(out), nullptr, false);
  if (j.is_discarded() || !j.contains("ms_per_input")) return 0;
  return j["ms_per_input"].get<double>();
}

}  // namespace

void bench_blazepose(Session& session) {
  const std::string data = kSource + "/vmp/data/landmarks/";
  const std::vector<float> crop = crop_floats(kSource + "/tests/data/blazepose/squats_24.png");
  bool announced = false;
  for (const char* model : {"lite", "full"}) {
    for (uint32_t batch : {1u, 4u}) {
      const std::string name = std::string("blazepose ") + model + (batch == 1 ? "" : " batch 4");
      if (!session.wants(name)) continue;
      if (!announced)
        session.section("stages: BlazePose GHUM landmark models (conv + depthwise FLOPs; verified: the original TFLite runtime's "
                        "goldens on a real crop)");
      announced = true;
      vmp::landmarks::LandmarkModel m(session.device(), data + "pose_landmark_" + model + ".safetensors", batch);
      Row r{name, "stages", {}, graph_flops(m.graph().graph), false};
      std::vector<float> images;
      for (uint32_t b = 0; b < batch; ++b) images.insert(images.end(), crop.begin(), crop.end());
      // Verify: the crop's landmarks against the goldens of the original runtime (crop 1 = squats_24).
      const nlohmann::json goldens =
          nlohmann::json::parse(std::ifstream(kSource + "/tests/data/blazepose/goldens_" + model + ".json"), nullptr, false);
      const auto out = m.run(images);
      if (goldens.is_discarded()) {
        r.unverified_why = "no goldens";
      } else {
        std::vector<float> want = goldens["crops"][1]["landmarks"].get<std::vector<float>>(), got;
        for (uint32_t b = 0; b < batch; ++b) got.insert(got.end(), out[b].landmarks.begin(), out[b].landmarks.end());
        std::vector<float> wants;
        for (uint32_t b = 0; b < batch; ++b) wants.insert(wants.end(), want.begin(), want.end());
        session.verify(r, got, wants, 1e-3f);
      }
      if (!r.ok) {
        session.emit(std::move(r));
        continue;
      }
      r.timing.wall_ms = time_calls(session.repeat(), [&] { m.run(images); });
      const double fps = batch * 1000.0 / r.timing.wall_ms.median;
      r.items = batch, r.item_unit = "crops";
      session.emit(std::move(r));
      std::printf("  %-48s   %.1f crops/s | %zu nodes, %u ADDs fused | %.1f MiB activations\n", "", fps,
                  m.graph().graph.nodes().size(), m.graph().fused_adds, m.executor().plan().peak / 1048576.0);
      if (batch == 1) {
        const double peer = tflite_peer_ms(model, crop, session.repeat());
        session.rows().back().tflite_ms = peer;
        if (peer > 0)
          std::printf("  %-48s   original TFLite runtime (WASM + XNNPACK, Node, 1 thread): %.1f ms -> vmp %.2fx its speed\n", "",
                      peer, peer / session.rows().back().timing.wall_ms.median);
        else
          std::printf("  %-48s   original TFLite runtime: not run (needs node and vmp/landmarks/upstream's packages)\n", "");
      }
    }
  }
  // The whole tracker on the bundled clip, as `vmp landmarks` runs it. Verified: its points on the
  // first frames against MediaPipe's own results for the clip (vmp/data/video), mean within 5 px for
  // full and 8 for lite
  // (test_blazepose holds the whole clip to its figures); work: the landmark model's FLOPs a frame.
  for (const char* model : {"lite", "full"}) {
    const std::string name = std::string("blazepose tracking ") + model + " (pose_squats.mp4)";
    if (!session.wants(name)) continue;
    cv::VideoCapture cap(kSource + "/vmp/data/video/pose_squats.mp4");
    std::vector<cv::Mat> frames;
    for (cv::Mat f; frames.size() < 20 && cap.read(f);) frames.push_back(f.clone());
    const nlohmann::json want =
        nlohmann::json::parse(std::ifstream(kSource + "/vmp/data/video/pose_squats.full.json"), nullptr, false);
    Row r{name, "pipeline", {}, 0, false};
    if (frames.empty() || want.is_discarded()) {
      r.ok = false;
      r.note = "vmp/data/video/pose_squats.mp4 or its expected outputs are missing";
      session.emit(std::move(r));
      continue;
    }
    vmp::landmarks::PoseTrackerOptions o;
    o.landmark_weights = data + "pose_landmark_" + model + ".safetensors";
    o.detector_weights = data + "pose_detection.safetensors";
    vmp::landmarks::PoseTracker tracker(session.device(), o);
    double error = 0;
    size_t count = 0, index = 0;
    for (const cv::Mat& f : frames) {  // the first pass builds the graphs and is the check
      const auto p = tracker.process(f.data, uint32_t(f.cols), uint32_t(f.rows), double(index) / 5.0);
      for (size_t j = 0; p.found && j < vmp::landmarks::kBodyLandmarks; ++j, count += 2)
        error += std::abs(p.landmarks[j].x - want[index][j][0].get<double>()) +
                 std::abs(p.landmarks[j].y - want[index][j][1].get<double>());
      ++index;
    }
    // MediaPipe's results are the full model's: lite, a smaller network, is held to a looser bound.
    const double mean = count ? error / double(count) : 1e9, bound = std::string(model) == "full" ? 5.0 : 8.0;
    r.verified = mean <= bound;
    if (!r.verified) {
      r.ok = false;
      r.note = "landmarks " + std::to_string(mean) + " px from MediaPipe's on average (more than " + std::to_string(bound) + ")";
      session.emit(std::move(r));
      continue;
    }
    r.work = graph_flops(tracker.landmark_model()->graph().graph) * double(frames.size());
    r.timing.wall_ms = time_calls(session.repeat(), [&] {
      for (const cv::Mat& f : frames) {
        tracker.process(f.data, uint32_t(f.cols), uint32_t(f.rows), double(index) / 5.0);
        ++index;
      }
    });
    const double fps = frames.size() * 1000.0 / r.timing.wall_ms.median;
    r.items = double(frames.size()), r.item_unit = "frames";
    session.emit(std::move(r));
    std::printf("  %-48s   %.1f frames/s over %zu frames of 720x1280 (tracking, heatmap refinement on; %.2f px from "
                "MediaPipe's points on average)\n", "", fps, frames.size(), mean);
  }
  capture_entries(session);
  live_capture_entries(session);
}

namespace {

// The whole default capture (vmp capture's path: BlazePose tracked, the landmark lifter and the prior's
// generator in 32-frame windows at 25 fps, posed and projected) on the bundled real clip, with the lite
// and the full landmark model. Verified: the captured skeleton's 12 points that BlazePose shares with SMPL
// (hips, knees, ankles, shoulders, elbows, wrists), projected into the frame, against MediaPipe's own
// landmarks for the clip: mean within kCaptureBoundPx. Work: the landmark model's FLOPs a frame.
constexpr double kCaptureBoundPx = 100;  // the shipped model: 42.9 px; barely trained weights: 640 px
constexpr double kWalkBoundPx = 30;      // the walk against its render's joints: the shipped model 5.2 px
const int kSmplOfBlazePose[12][2] = {{23, 1}, {24, 2}, {25, 4}, {26, 5}, {27, 7}, {28, 8},
                                     {11, 16}, {12, 17}, {13, 18}, {14, 19}, {15, 20}, {16, 21}};

}  // namespace

namespace {

// One capture entry: the clip captured once (building the graphs) and checked by `error_px` (the
// captured 2-D joints' mean distance from the clip's reference, px) against `bound_px`, then timed.
void capture_entry(Session& session, const std::string& name, const char* model, const std::string& video,
                   const std::string& missing_why, bool have_reference, double bound_px, const char* against,
                   const std::function<double(const vmp::VideoMotion&)>& error_px, const char* clip,
                   bool mirror_average = true, bool fit = true, bool mirrored_crop = true) {
  Row r{name, "pipeline", {}, 0, false};
  ShippedCapture shipped = shipped_capture(session.device(), model);
  if (!shipped.model || !have_reference || !fs::exists(video)) {
    r.ok = false;
    r.note = shipped.model ? missing_why : shipped.missing;
    session.emit(std::move(r));
    return;
  }
  vmp::Model& m = *shipped.model;
  vmp::CaptureOptions o = shipped.options;
  o.mirror_average = mirror_average;
  o.blazepose.average_mirrored_crop = mirrored_crop;
  if (!fit) o.fit.iterations = 0;
  vmp::VideoMotion out = vmp::capture_video(m, video, o);  // builds the graphs; the check
  const double mean = error_px(out);
  r.verified = mean <= bound_px;
  if (!r.verified) {
    r.ok = false;
    r.note = "the captured joints are " + std::to_string(mean) + " px from " + against + " on average";
    session.emit(std::move(r));
    return;
  }
  const size_t T = out.motion.frames;
  r.work = graph_flops(vmp::landmarks::LandmarkModel(session.device(), o.blazepose.landmark_weights).graph().graph) * double(T);
  r.timing.wall_ms = time_calls(session.repeat(), [&] { out = vmp::capture_video(m, video, o); });
  r.items = double(T), r.item_unit = "frames";
  const double fps = double(T) * 1000.0 / r.timing.wall_ms.median;
  session.emit(std::move(r));
  std::printf("  %-48s   %.1f frames/s end to end over %zu frames of %s (%zu lifter windows at 25 fps); the joints %.1f px "
              "from %s on average\n", "", fps, T, clip, out.windows, mean, against);
}

}  // namespace

void capture_entries(Session& session) {
  const nlohmann::json mediapipe =
      nlohmann::json::parse(std::ifstream(kSource + "/vmp/data/video/pose_squats.full.json"), nullptr, false);
  // The 12 points BlazePose shares with SMPL, projected into the frame, against MediaPipe's landmarks.
  const auto from_mediapipe = [&](const vmp::VideoMotion& out) {
    double error = 0;
    size_t count = 0;
    for (size_t t = 0; t < out.motion.frames && t < mediapipe.size(); ++t)
      for (const auto& jb : kSmplOfBlazePose) {
        error += std::hypot(out.joints_2d[t * 48 + 2 * jb[1]] - mediapipe[t][jb[0]][0].get<double>(),
                            out.joints_2d[t * 48 + 2 * jb[1] + 1] - mediapipe[t][jb[0]][1].get<double>());
        ++count;
      }
    return count ? error / double(count) : 1e9;
  };
  for (const char* model : {"lite", "full"}) {
    const std::string name = std::string("capture, landmark model ") + model + " (pose_squats.mp4)";
    if (session.wants(name))
      capture_entry(session, name, model, kSource + "/vmp/data/video/pose_squats.mp4", "the clip's expected outputs are missing",
                    !mediapipe.is_discarded(), kCaptureBoundPx, "MediaPipe's points", from_mediapipe, "720x1280 at 5 fps");
  }
  // The quick start's accuracy clip (CMU 35_03 drawn on the stand-in body, 640x480 at 25 fps, built
  // into build/share/vmp): video at the lifter's own rate, so one lifter frame per video frame where
  // the 5 fps squats clip has five. Verified: all 24 captured joints against the render's true ones.
  // The same with one landmark pass a frame (--no-mirrored-crop), without the fit to the image points
  // (--fit 0), and with one lifter pass a window as well (--fit 0 --no-mirror-average): what the
  // mirrored crop, the fit and the mirror image cost.
  struct Form {
    std::string name;
    bool mirror, fit, mirrored_crop;
  };
  const Form forms[] = {{"capture, landmark model full (walk.mp4, 25 fps)", true, true, true},
                        {"capture, landmark model full, one crop (walk.mp4, 25 fps)", true, true, false},
                        {"capture, landmark model full, no fit (walk.mp4, 25 fps)", true, false, true},
                        {"capture, landmark model full, no fit, no mirror average (walk.mp4, 25 fps)", false, false, true}};
  if (std::none_of(std::begin(forms), std::end(forms), [&](const Form& f) { return session.wants(f.name); })) return;
  const nlohmann::json labels =
      nlohmann::json::parse(std::ifstream(std::string(VMP_BINARY_DIR) + "/share/vmp/walk_labels.json"), nullptr, false);
  const auto from_render = [&](const vmp::VideoMotion& out) {
    double error = 0;
    size_t count = 0;
    for (size_t t = 0; t < out.motion.frames && t < labels["per_frame"].size(); ++t)
      for (size_t j = 0; j < 24; ++j, ++count) {
        const auto& p = labels["per_frame"][t]["joints_2d"][j];
        error += std::hypot(out.joints_2d[t * 48 + 2 * j] - p[0].get<double>(), out.joints_2d[t * 48 + 2 * j + 1] - p[1].get<double>());
      }
    return count ? error / double(count) : 1e9;
  };
  for (const Form& f : forms) {
    if (!session.wants(f.name)) continue;
    capture_entry(session, f.name, "full", std::string(VMP_BINARY_DIR) + "/share/vmp/walk.mp4",
                  "build/share/vmp/walk.mp4 or its labels are missing (made by the build)", !labels.is_discarded(), kWalkBoundPx,
                  "the render's joints", from_render, "640x480 at 25 fps", f.mirror, f.fit, f.mirrored_crop);
  }
}

}  // namespace bench
