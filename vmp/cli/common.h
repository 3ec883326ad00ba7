// SPDX-License-Identifier: MIT
// What every `vmp` subcommand shares: the device and model options, opening them with the notes a
// user must see (random weights said plainly), the progress line, and the output folder.
#pragma once
#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "engine/device.h"
#include "vmp/landmarks/pose_tracker.h"
#include "vmp/model/model.h"
#include "vmp/motion/rigs.h"

namespace vmp::cli {

struct CommonOptions {
  std::string device;  // index or name substring; empty: VMP_DEVICE, else the best device
  bool validate = false;
  std::string model;   // a model folder; empty: the built-in random-init weights
  std::string config = "base";  // the built-in weights' config
  bool config_given = false;     // --config was on the command line: the random-init weights were asked for
  std::string body;    // an SMPL-format body file; empty: the model folder's, else the synthetic body
  bool quiet = false;
};

// --device, --validate, --quiet, and (with_model) --model, --config, --body.
void add_common_options(CLI::App& sub, CommonOptions& o, bool with_model);

// --body for commands without a model folder (eval, synth, render, convert): the synthetic stand-in
// body unless one is given.
void add_body_option(CLI::App& sub, std::string& body);

std::unique_ptr<engine::Device> open_device(const CommonOptions& o);
// The model folder, or the random-init weights with a note on stderr; the body from --body, the
// folder, or the synthetic stand-in. `describe` receives a one-line description of where the weights
// came from (for the outputs' metadata).
// Without --model (and without --config, which asks for the random-init weights): the shipped model
// of that kind, the motion prior (rectify, sample, interpolate, eval) or the capture model (capture).
enum class DefaultModel { random_init, prior, capture };
std::unique_ptr<Model> open_model(engine::Device& device, const CommonOptions& o, std::string* describe,
                                  DefaultModel fallback = DefaultModel::random_init);
std::shared_ptr<const BodyModel> open_body(const CommonOptions& o);

// Fails (engine::Error) unless the model has the motion generator and (encoder) the motion encoder,
// naming the model folder they came from.
void require_prior(const Model& m, const std::string& folder, bool encoder);

// Fails (engine::Error) if validation is on and the layer reported anything.
void check_validation(const engine::Device& device);

// --rig map.json for commands that read BVH files: a skeleton vmp does not know, mapped onto SMPL's
// joints (vmp/motion/rigs.h); rig_option reads it, or gives nothing when the option was not used.
void add_rig_option(CLI::App& sub, std::string& rig);
std::optional<RigMap> rig_option(const std::string& rig);

// Creates the folder (and its parents) if needed; throws if it cannot.
void make_folder(const std::string& dir);
// Fails early (before long work) if `dir` exists and is not a folder.
void check_output_folder(const std::string& dir);
std::string join(const std::string& dir, const std::string& name);

// The tracker's weights: `model` is lite, full or heavy (the shipped conversions, vmp/data/landmarks; heavy
// is converted on demand) or a converted file; `detector` empty: the shipped person detector. Throws
// (engine::Error) naming what is not installed.
landmarks::PoseTrackerOptions blazepose_options(const std::string& model, const std::string& detector = "");

// One line on stderr, redrawn in place on a terminal, else printed every few seconds.
class ProgressLine {
 public:
  explicit ProgressLine(bool quiet);
  ~ProgressLine();
  void update(const char* stage, size_t done, size_t total, const char* unit = "frames");
  void done();

 private:
  bool quiet_, tty_, open_ = false;
  std::string stage_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace vmp::cli
