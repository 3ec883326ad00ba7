// SPDX-License-Identifier: MIT
#include "vmp/model/model_folder.h"

#include <filesystem>

#include "engine/error.h"
#include "engine/safetensors.h"
#include "vmp/body/synthetic_body.h"
#include "vmp/model/random_weights.h"

namespace vmp {
namespace fs = std::filesystem;

namespace {

void configs_of(const std::string& config, MotionConfig& motion, VideoEncoderConfig& video) {
  if (config == "base") {
    motion = MotionConfig::base();
    video = VideoEncoderConfig::base();
  } else if (config == "tiny") {
    motion = MotionConfig::tiny();
    video = VideoEncoderConfig::tiny();
  } else {
    VMP_FAIL("unknown model config '" + config + "' (choose base or tiny)");
  }
}

}  // namespace

ModelFiles model_folder(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    if (fs::exists(dir, ec))
      VMP_FAIL("'" + dir + "' is a file; a model is a folder holding motion_encoder.safetensors, "
               "motion_generator.safetensors and video_encoder.safetensors");
    VMP_FAIL("model folder '" + dir + "' does not exist");
  }
  auto file = [&](const char* name) {
    const fs::path p = fs::path(dir) / name;
    return fs::is_regular_file(p, ec) ? p.string() : std::string();
  };
  ModelFiles f{file("motion_encoder.safetensors"), file("motion_generator.safetensors"),
               file("video_encoder.safetensors"), file("body.safetensors"), file("fit_directions.safetensors")};
  if (f.motion_encoder.empty() && f.motion_generator.empty() && f.video_encoder.empty())
    VMP_FAIL("model folder '" + dir + "' holds none of motion_encoder.safetensors, motion_generator.safetensors, "
             "video_encoder.safetensors");
  return f;
}

std::string installed_share_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : (exe.parent_path() / ".." / "share" / "vmp").string();
}

namespace {

// vmp/data/NAME beside the running program (as installed) or in the source tree, if it holds `file`.
std::string shipped_folder(const char* name, const char* file) {
  std::error_code ec;
  std::vector<fs::path> candidates;
  const std::string share = installed_share_dir();
  if (!share.empty()) candidates.push_back(fs::path(share) / name);
#ifdef VMP_SOURCE_DATA_DIR
  candidates.push_back(fs::path(VMP_SOURCE_DATA_DIR) / name);
#endif
  for (const fs::path& c : candidates)
    if (fs::is_regular_file(c / file, ec)) return fs::weakly_canonical(c, ec).string();
  return "";
}

}  // namespace

std::string shipped_prior_folder() { return shipped_folder("prior", "motion_generator.safetensors"); }

std::string shipped_capture_folder() { return shipped_folder("capture", "video_encoder.safetensors"); }

std::string shipped_hrnet_capture_folder() { return shipped_folder("capture_hrnet", "video_encoder.safetensors"); }

std::string shipped_landmarks_folder() { return shipped_folder("landmarks", "pose_detection.safetensors"); }

ModelSources random_model(const std::string& config) {
  ModelSources s;
  configs_of(config, s.motion, s.video);
  s.motion_encoder = s.motion_generator = s.video_encoder = random_model_weight;
  s.body = std::make_shared<BodyModel>(make_synthetic_body().model);
  return s;
}

std::shared_ptr<const BodyModel> open_body(const std::string& body, const std::string& folder) {
  if (!body.empty()) return std::make_shared<BodyModel>(load_body_model(body));
  if (!folder.empty()) {
    const std::string in_folder = model_folder(folder).body;
    if (!in_folder.empty()) return std::make_shared<BodyModel>(load_body_model(in_folder));
  }
  return std::make_shared<BodyModel>(make_synthetic_body().model);
}

std::unique_ptr<Model> open_model(engine::Device& device, const std::string& folder, const std::string& config,
                                  const std::string& body, std::string* weights) {
  std::unique_ptr<Model> m;
  if (folder.empty()) {
    ModelSources s = random_model(config);
    if (!body.empty()) s.body = open_body(body, "");
    m = std::make_unique<Model>(device, std::move(s));
    if (weights) *weights = "built-in random-init '" + config + "' weights (not trained)";
  } else {
    ModelFiles f = model_folder(folder);
    f.body.clear();  // open_body decides
    m = std::make_unique<Model>(device, f);
    m->set_body(open_body(body, folder));
    if (weights) *weights = "model folder " + folder;
  }
  return m;
}

void write_random_model(const std::string& dir, const std::string& config) {
  MotionConfig motion;
  VideoEncoderConfig video;
  configs_of(config, motion, video);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec)) VMP_FAIL("cannot create the model folder '" + dir + "'");
  for (const char* kind : {"motion_encoder", "motion_generator", "video_encoder"}) {
    const bool is_video = kind == std::string("video_encoder");
    const engine::Graph g = stage_graph(kind, 1, is_video ? 4 : 2, motion, video);
    std::vector<engine::TensorToWrite> tensors;
    for (const engine::TensorDesc& d : g.tensors()) {
      if (d.role != engine::Role::weight) continue;
      tensors.push_back({d.name, std::vector<uint64_t>(d.shape.begin(), d.shape.end()), random_model_weight(d), {}});
    }
    const std::string json = is_video ? video.to_json() : motion.to_json();
    engine::write_safetensors((fs::path(dir) / (std::string(kind) + ".safetensors")).string(), tensors,
                              {{"config", json}, {"weights", "random-init (vmp init-model), not trained"}});
  }
  write_body_model((fs::path(dir) / "body.safetensors").string(), make_synthetic_body());
}

}  // namespace vmp
