// SPDX-License-Identifier: MIT
#include "vmp/cli/common.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "engine/error.h"
#include "vmp/model/model_folder.h"

namespace vmp::cli {

void add_common_options(CLI::App& sub, CommonOptions& o, bool with_model) {
  sub.add_option("--device", o.device, "Vulkan device: index or name substring (default: VMP_DEVICE, else the best GPU)");
  sub.add_flag("--validate", o.validate, "turn on the Vulkan validation layer; any message it prints fails the run");
  sub.add_flag("-q,--quiet", o.quiet, "no progress line");
  if (!with_model) return;
  sub.add_option("--model", o.model,
                 "model folder (motion_encoder / motion_generator / video_encoder .safetensors, optional body.safetensors); "
                 "default: the shipped motion prior (vmp/data/prior) for rectify, sample, interpolate and eval, the "
                 "shipped capture model (vmp/data/capture) for capture; otherwise built-in random-init weights (NOT trained)");
  sub.add_option("--config", o.config, "use the built-in random-init weights (NOT trained) of this config instead of "
                                       "a model folder")
      ->check(CLI::IsMember({"base", "tiny"}))
      ->each([&o](const std::string&) { o.config_given = true; })
      ->capture_default_str();
  sub.add_option("--body", o.body, "SMPL-format body model (.safetensors or .npz; see vmp/reference/convert_smpl.py); "
                                   "default: the model folder's body.safetensors, else the synthetic stand-in body");
}

void add_body_option(CLI::App& sub, std::string& body) {
  sub.add_option("--body", body, "SMPL-format body model (default: the synthetic stand-in body)");
}

void add_rig_option(CLI::App& sub, std::string& rig) {
  sub.add_option("--rig", rig,
                 "a JSON map of a BVH skeleton vmp does not know onto SMPL's 24 joints: {\"metres_per_unit\": 0.01, "
                 "\"joints\": {\"pelvis\": \"Hips\", ...}} (docs/FORMATS.md: Motion files); default: recognise the rig by its joint names");
}

std::optional<RigMap> rig_option(const std::string& rig) {
  if (rig.empty()) return std::nullopt;
  return load_rig_map(rig);
}

std::unique_ptr<engine::Device> open_device(const CommonOptions& o) {
  engine::DeviceOptions d;
  d.selector = o.device;
  if (o.validate) d.validation = 1;
  d.log_choice = !o.quiet;
  return std::make_unique<engine::Device>(d);
}

std::shared_ptr<const BodyModel> open_body(const CommonOptions& o) { return vmp::open_body(o.body, o.model); }

std::unique_ptr<Model> open_model(engine::Device& device, const CommonOptions& given, std::string* describe,
                                  DefaultModel fallback) {
  CommonOptions o = given;
  std::string shipped;  // "motion prior" or "capture model" when the default folder is used
  if (o.model == "hrnet" && fallback == DefaultModel::capture && !std::filesystem::is_directory(o.model)) {
    o.model = shipped_hrnet_capture_folder();
    if (o.model.empty()) VMP_FAIL("--model hrnet: the HRNet capture model is not installed (vmp/data/capture_hrnet)");
    shipped = "HRNet capture model";
  }
  if (o.model.empty() && !o.config_given && fallback != DefaultModel::random_init) {
    const bool prior = fallback == DefaultModel::prior;
    o.model = prior ? shipped_prior_folder() : shipped_capture_folder();
    if (!o.model.empty()) shipped = prior ? "motion prior" : "capture model";
    if (!o.model.empty() && !o.quiet) std::fprintf(stderr, "vmp: using the shipped %s %s\n", shipped.c_str(), o.model.c_str());
  }
  if (o.model.empty())
    std::fprintf(stderr,
                 "vmp: NOTE: no --model given, running the built-in random-init '%s' weights: the model is NOT trained, "
                 "so its motions are not meaningful (they exercise the whole pipeline). Pass --model DIR for real weights.\n",
                 o.config.c_str());
  auto model = vmp::open_model(device, o.model, o.config, o.body, describe);
  if (describe && !shipped.empty()) *describe = "the shipped " + shipped + " (" + o.model + ")";
  return model;
}

void require_prior(const Model& m, const std::string& folder, bool encoder) {
  if ((encoder && !m.has_stage("motion_encoder")) || !m.has_stage("motion_generator"))
    VMP_FAIL("this command needs the motion " + std::string(encoder ? "encoder and generator" : "generator") +
             "; the model folder '" + folder + "' lacks it");
}

void check_validation(const engine::Device& device) {
  if (device.validation_enabled() && device.validation_messages() > 0)
    VMP_FAIL("the validation layer reported " + std::to_string(device.validation_messages()) +
             " message(s); the last: " + device.last_validation_message());
}

void make_folder(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!std::filesystem::is_directory(dir, ec)) VMP_FAIL("cannot create the output folder '" + dir + "'");
}

void check_output_folder(const std::string& dir) {
  std::error_code ec;
  if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec))
    VMP_FAIL("the output '" + dir + "' exists and is not a folder");
}

std::string join(const std::string& dir, const std::string& name) { return (std::filesystem::path(dir) / name).string(); }

landmarks::PoseTrackerOptions blazepose_options(const std::string& model, const std::string& detector) {
  const std::string shipped = shipped_landmarks_folder();
  landmarks::PoseTrackerOptions o;
  o.landmark_weights = model;  // a converted file of the user's, unless it names a shipped model
  if (model == "lite" || model == "full" || model == "heavy") {
    const std::string path = shipped.empty() ? "" : join(shipped, "pose_landmark_" + model + ".safetensors");
    if (path.empty() || !std::ifstream(path))
      VMP_FAIL("the BlazePose " + model + " model is not installed" +
               (model == "heavy" ? std::string(" (it is converted on demand: `vmp convert-tflite "
                                               "vmp/landmarks/upstream/node_modules/@mediapipe/pose/pose_landmark_heavy.tflite "
                                               "-o heavy.safetensors`, then --model heavy.safetensors)")
                                 : std::string(" (vmp/data/landmarks)")));
    o.landmark_weights = path;
  }
  o.detector_weights = detector.empty() ? (shipped.empty() ? "" : join(shipped, "pose_detection.safetensors")) : detector;
  if (o.detector_weights.empty()) VMP_FAIL("BlazePose's person detector is not installed (vmp/data/landmarks)");
  return o;
}

ProgressLine::ProgressLine(bool quiet)
    : quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0), start_(std::chrono::steady_clock::now()), last_(start_) {}

ProgressLine::~ProgressLine() {
  if (open_ && tty_) std::fputc('\n', stderr);
}

void ProgressLine::update(const char* stage, size_t done_units, size_t total, const char* unit) {
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  if (stage_ != stage) {
    if (open_ && tty_) std::fputc('\n', stderr);
    open_ = false;  // a new stage's first update always shows
    stage_ = stage;
    start_ = last_ = now;
  }
  const bool finished = total && done_units >= total;
  const double since_last = std::chrono::duration<double>(now - last_).count();
  if (!finished && since_last < (tty_ ? 0.2 : 5.0) && open_) return;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? done_units / elapsed : 0;
  char buf[200];
  if (total)
    std::snprintf(buf, sizeof buf, "%s: %zu/%zu %s (%.0f%%), %.2f %s/s", stage, done_units, total, unit,
                  100.0 * done_units / total, rate, unit);
  else
    std::snprintf(buf, sizeof buf, "%s: %zu %s, %.2f %s/s", stage, done_units, unit, rate, unit);
  std::fprintf(stderr, tty_ ? "\r%-78s" : "%s\n", buf);
  std::fflush(stderr);
  open_ = true;
  last_ = now;
}

void ProgressLine::done() {
  if (open_ && tty_ && !quiet_) std::fputc('\n', stderr);
  open_ = false;
}

}  // namespace vmp::cli
