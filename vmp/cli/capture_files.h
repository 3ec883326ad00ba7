// SPDX-License-Identifier: MIT
// What `vmp capture` and `vmp capture --live` share: their options, and the files a capture is written
// to (motion.npz, motion.json, motion.bvh, and on request motion.glb and view.html), each atomically.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vmp/capture/capture_pipeline.h"
#include "vmp/cli/common.h"

namespace vmp::cli {

struct CaptureArgs {
  CommonOptions common;
  std::string input, out = "capture", overlay;
  std::string manifest, shard;
  bool gltf = false, html = false;
  std::string landmark_model = "full";  // the landmark lifter's BlazePose model
  bool mirrored_crop = true;            // BlazePose also on each crop mirrored, the two averaged (PoseTrackerOptions)
  CaptureOptions capture;
  // --live
  bool live = false;
  std::string size;     // WxH of raw frames on standard input
  double flush_s = 2;   // seconds between rewrites of the files while the stream runs
  bool provisional = false;  // those rewrites also hold the frames not final yet, posed now
};

// motion.json's document.
nlohmann::json capture_json(const CaptureArgs& a, const std::string& input, const VideoMotion& r, const std::string& weights);
// Writes the capture's files into `out` (made if missing); returns their paths.
std::vector<std::string> write_capture_files(Model& model, const CaptureArgs& a, const std::string& input, const VideoMotion& r,
                                             const std::string& weights, const std::string& out,
                                             const nlohmann::json& json_extra = nlohmann::json::object());
std::string size_of(const std::string& path);
void print_weights_note(const std::string& weights);
std::unique_ptr<Model> open_capture_model(engine::Device& device, const CaptureArgs& a, std::string* weights);

// vmp capture --live SOURCE (cmd_capture_live.cpp).
int run_live(CaptureArgs& a);

}  // namespace vmp::cli
