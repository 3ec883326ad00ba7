// SPDX-License-Identifier: MIT
// vmp::Model: the whole VMP model behind four calls, on host vectors. Each call compiles its graph for
// the (clips, frames) it is given the first time and reuses it after, so a program that always passes
// the same sizes pays the compile once.
//
//   vmp::Model model(device, {"motion_encoder.safetensors", "motion_generator.safetensors",
//                             "video_encoder.safetensors", "smpl.safetensors"});
//   vmp::Capture c = model.capture(images, {1, 16});  // 16 frames -> motion, joints, vertices
//
// The lower level under vmp/vmp.h's Session. A Model holds a reference to its device (which must
// outlive it), owns its weights (files are memory-mapped for its lifetime) and compiled stages, and
// is used by one thread at a time; Models on one device are independent. Errors: engine::Error.
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "engine/device.h"
#include "engine/executor.h"
#include "vmp/body/body_model.h"
#include "vmp/model/motion_vae.h"
#include "vmp/model/video_encoder.h"

namespace vmp {

// Weight blobs written by vmp/reference/model.py's export() (the config travels in the metadata) and
// a body model (vmp/body/body_model.h). Any may be empty: the calls that need a missing one say so.
// fit_directions: the latent directions the fit to image points moves along (vmp/capture/image_point_fit.h;
// vmp/reference/fit_directions.py writes them): tensor "directions" [k, d], orthonormal rows.
struct ModelFiles {
  std::string motion_encoder, motion_generator, video_encoder, body, fit_directions;
};

// Weights already in memory (or made up, as vmp_bench does): a source per stage with its config.
struct ModelSources {
  engine::WeightSource motion_encoder, motion_generator, video_encoder;  // empty: not loaded
  MotionConfig motion;
  VideoEncoderConfig video;
  std::shared_ptr<const BodyModel> body;  // null: no body model
};

// A batch of clips of `frames` frames each; lengths[b] <= frames is clip b's real length (the rest is
// padding); empty lengths: every clip is full.
struct Clips {
  uint32_t count = 1, frames = 16;
  std::vector<uint32_t> lengths;
};

struct Latent {
  std::vector<float> mu, logvar;  // [clips, d]
};

struct VideoCode {
  Latent z;
  std::vector<float> cam;     // [clips * frames, 3]: weak-perspective camera [s, cx, cy] per frame
  std::vector<float> orient;  // [clips, 6]: each clip's camera rotation, 6D (docs/MODEL.md D11)
};

// The generator's motion [clips, frames, 157] (the prior's canonical heading, y up) as the camera sees
// it: every valid frame's root rotation and translation turned by its clip's rotation
// rot6d_to_matrix(orient[b]) (vmp/reference/model.py to_camera); padded frames are left zero.
void to_camera(std::vector<float>& motion, const std::vector<float>& orient, const Clips& clips);

// ModelFiles::fit_directions' tensor [k, latent], checked: its shape and that its rows are orthonormal.
std::vector<float> load_fit_directions(const std::string& path, uint32_t latent);

struct Capture {
  std::vector<float> motion;    // [clips, frames, 157] in the camera frame (x right, y down, z forward): to_camera
                                // of the decoded video mu; [translation | 24 x 6D rotations | betas], padding zeroed
  std::vector<float> cam;       // [clips * frames, 3]
  std::vector<float> orient;    // [clips, 6]
  std::vector<float> joints;    // [clips * frames, 24, 3] (empty without a body model)
  std::vector<float> vertices;  // [clips * frames, V, 3] (empty without a body model)
};

// The graph of one stage ("motion_encoder", "motion_generator" or "video_encoder") for `clips` clips
// of `frames` frames (for the video encoder a multiple of 4), with its inputs and outputs marked.
engine::Graph stage_graph(const std::string& kind, uint32_t clips, uint32_t frames, const MotionConfig& motion,
                          const VideoEncoderConfig& video);

class Model {
 public:
  Model(engine::Device& device, const ModelFiles& files);
  Model(engine::Device& device, ModelSources sources);
  ~Model();
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;

  const MotionConfig& motion_config() const { return motion_cfg_; }
  // The body model pose() and capture() use (null: none); set_body replaces it.
  const BodyModel* body() const { return body_.get(); }
  void set_body(std::shared_ptr<const BodyModel> body);
  // Whether weights were given for a stage ("motion_encoder", "motion_generator", "video_encoder").
  bool has_stage(const std::string& kind) const { return source(kind) != nullptr; }
  const VideoEncoderConfig& video_config() const { return video_cfg_; }
  engine::Device& device() const { return device_; }
  // The latent directions of ModelFiles::fit_directions, [k, d] row-major (empty: none were given).
  const std::vector<float>& fit_directions() const { return fit_directions_; }

  // motion [clips, frames, 157] -> the clips' latent distribution.
  Latent encode_motion(const std::vector<float>& motion, const Clips& clips);
  // z [clips, d] -> motion [clips, frames, 157] (padded frames zeroed, betas averaged over valid frames).
  std::vector<float> decode(const std::vector<float>& z, const Clips& clips);
  // The same, run on the generator's stage of `batch` clips (batch >= clips.count), the extra ones copies of the
  // last: a stage of a new batch size is a new executor (its memory and weights), dearer than a few more latents
  // where an iterative fit decodes batches of varying size. Returns the clips.count clips asked for.
  std::vector<float> decode(const std::vector<float>& z, const Clips& clips, uint32_t batch);
  // images [clips * frames, image, image, 3] (normalised RGB, each clip's frames contiguous).
  VideoCode encode_video(const std::vector<float>& images, const Clips& clips);
  // encode_video, decode its mu, turn it to the camera (to_camera), and pose the body model with it.
  Capture capture(const std::vector<float>& images, const Clips& clips);
  // Joints [frames, 24, 3] and vertices [frames, V, 3] for motion [frames, 157].
  void pose(const std::vector<float>& motion, uint32_t frames, std::vector<float>& joints, std::vector<float>& vertices);

  // How many stage graphs have been compiled (one per stage and size; reused after).
  size_t compiled_stage_count() const { return stages_.size(); }
  // Device memory the compiled stages' activations take (each stage's planned peak, summed).
  uint64_t activation_bytes() const;
  // Device memory the compiled stages' weights take (each stage holds its own copy).
  uint64_t weight_bytes() const;

 private:
  struct Stage;
  Stage& stage(const std::string& kind, const Clips& clips);
  std::vector<float> valid_of(const Clips& clips, uint32_t frames) const;

  const engine::WeightSource* source(const std::string& kind) const;
  void check_latent_sizes() const;  // capture feeds the video encoder's mu to the generator

  engine::Device& device_;
  MotionConfig motion_cfg_;
  VideoEncoderConfig video_cfg_;
  std::unique_ptr<engine::OpRegistry> ops_;
  std::map<std::string, std::unique_ptr<engine::SafetensorsFile>> blobs_;  // what file sources read
  std::map<std::string, engine::WeightSource> sources_;
  std::map<std::tuple<std::string, uint32_t, uint32_t>, std::unique_ptr<Stage>> stages_;
  std::shared_ptr<const BodyModel> body_;
  std::vector<float> fit_directions_;
  struct Body;
  std::unique_ptr<Body> posing_;
};

}  // namespace vmp
