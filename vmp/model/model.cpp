// SPDX-License-Identifier: MIT
#include "vmp/model/model.h"

#include <algorithm>
#include <cmath>

#include "engine/buffer.h"
#include "engine/error.h"
#include "engine/executor.h"
#include "engine/safetensors.h"
#include "engine/stream.h"
#include "kernels/gemm.h"
#include "kernels/ops.h"
#include "kernels/smpl.h"
#include "vmp/math/rotations.h"
#include "vmp/motion/clips.h"

namespace vmp {

struct Model::Stage {
  engine::Graph graph;
  std::unique_ptr<engine::Executor> executor;
};

// The body layer, sized for the most frames posed so far.
struct Model::Body {
  kernels::Gemm gemm;
  std::unique_ptr<kernels::SmplLayer> layer;
  explicit Body(engine::Device& d) : gemm(d) {}
};

namespace {

constexpr uint32_t kBetas = 10, kRotOffset = 3, kBetaOffset = 3 + 24 * 6;

std::string config_of(const engine::SafetensorsFile& f, const std::string& path) {
  const auto& meta = f.metadata();
  const auto it = meta.find("config");
  if (it == meta.end()) VMP_FAIL("'" + path + "' has no config in its metadata (write it with vmp/reference/model.py export())");
  return it->second;
}

}  // namespace

engine::Graph stage_graph(const std::string& kind, uint32_t B, uint32_t T, const MotionConfig& mc,
                          const VideoEncoderConfig& video) {
  engine::Graph g;
  if (kind == "motion_encoder") {
    const auto out = add_motion_encoder(g, g.input("x", {B, T, mc.features}), g.input("key_padding", {B, T + 2}), mc);
    g.mark_output(out.mu);
    g.mark_output(out.logvar);
  } else if (kind == "motion_generator") {
    const auto out = add_motion_generator(g, g.input("z", {B, mc.d_model}), g.input("key_padding", {B, T}), mc);
    g.mark_output(out.raw);
  } else if (kind == "video_encoder") {
    VideoEncoderConfig vc = video;
    vc.clips = B;
    vc.frames = T;
    const auto out = add_video_encoder(g, g.input(vc.input_name(), vc.input_shape(B * T)), g.input("valid", {B, T}),
                                       g.input("key_padding", {B, T}), vc);
    for (engine::TensorId t : {out.mu, out.logvar, out.cam, out.orient}) g.mark_output(t);
  } else {
    VMP_FAIL("unknown model stage '" + kind + "'");
  }
  return g;
}

Model::Model(engine::Device& device, const ModelFiles& files)
    : device_(device), ops_(std::make_unique<engine::OpRegistry>()) {
  kernels::register_ops(*ops_);
  const std::pair<const char*, std::string> roles[] = {
      {"motion_encoder", files.motion_encoder}, {"motion_generator", files.motion_generator}, {"video_encoder", files.video_encoder}};
  std::string motion_from;
  for (const auto& [role, path] : roles) {
    if (path.empty()) continue;
    auto blob = std::make_unique<engine::SafetensorsFile>(path);
    const std::string json = config_of(*blob, path);
    if (role == std::string("video_encoder")) {
      video_cfg_ = VideoEncoderConfig::from_json(json);
    } else {
      const MotionConfig c = MotionConfig::from_json(json);
      if (!motion_from.empty() && (c.d_model != motion_cfg_.d_model || c.features != motion_cfg_.features))
        VMP_FAIL("'" + motion_from + "' and '" + path + "' hold different motion configs");
      motion_cfg_ = c;
      motion_from = path;
    }
    sources_[role] = engine::safetensors_weights(*blob);
    blobs_[role] = std::move(blob);
  }
  check_latent_sizes();
  if (!files.body.empty()) body_ = std::make_shared<BodyModel>(load_body_model(files.body));
  if (!files.fit_directions.empty()) fit_directions_ = load_fit_directions(files.fit_directions, motion_cfg_.d_model);
}

Model::Model(engine::Device& device, ModelSources s)
    : device_(device), motion_cfg_(s.motion), video_cfg_(s.video), ops_(std::make_unique<engine::OpRegistry>()),
      body_(std::move(s.body)) {
  kernels::register_ops(*ops_);
  if (s.motion_encoder) sources_["motion_encoder"] = std::move(s.motion_encoder);
  if (s.motion_generator) sources_["motion_generator"] = std::move(s.motion_generator);
  if (s.video_encoder) sources_["video_encoder"] = std::move(s.video_encoder);
  check_latent_sizes();
}

void Model::set_body(std::shared_ptr<const BodyModel> body) {
  body_ = std::move(body);
  posing_.reset();  // the body layer holds the old body's arrays
}

uint64_t Model::weight_bytes() const {
  uint64_t sum = 0;
  for (const auto& [key, stage] : stages_) sum += stage->executor->weight_bytes();
  return sum;
}

std::vector<float> load_fit_directions(const std::string& path, uint32_t latent) {
  const engine::SafetensorsFile file(path);
  const engine::TensorInfo& info = file.info("directions");
  if (info.shape.size() != 2 || info.shape[0] == 0 || info.shape[1] != latent)
    VMP_FAIL("'" + path + "': 'directions' must be [k, " + std::to_string(latent) + "] (the latent's size), k >= 1");
  std::vector<float> d = file.read_f32("directions");
  const size_t k = size_t(info.shape[0]);
  // The fit takes the directions as an orthonormal basis (its prior term and its step both assume it).
  for (size_t i = 0; i < k; ++i)
    for (size_t j = 0; j <= i; ++j) {
      double dot = 0;
      for (size_t c = 0; c < latent; ++c) dot += double(d[i * latent + c]) * d[j * latent + c];
      if (std::fabs(dot - (i == j ? 1.0 : 0.0)) > 1e-4)
        VMP_FAIL("'" + path + "': the rows of 'directions' are not orthonormal (rows " + std::to_string(j) + " and " +
                 std::to_string(i) + ": dot product " + std::to_string(dot) + ")");
    }
  return d;
}

void Model::check_latent_sizes() const {
  if (source("video_encoder") && source("motion_generator") && video_cfg_.d_model != motion_cfg_.d_model)
    VMP_FAIL("the video encoder's latent has " + std::to_string(video_cfg_.d_model) + " dimensions, the generator takes " +
             std::to_string(motion_cfg_.d_model));
}

const engine::WeightSource* Model::source(const std::string& kind) const {
  const auto it = sources_.find(kind);
  return it == sources_.end() ? nullptr : &it->second;
}

uint64_t Model::activation_bytes() const {
  uint64_t sum = 0;
  for (const auto& [key, stage] : stages_) sum += stage->executor->plan().peak;
  return sum;
}

Model::~Model() = default;

std::vector<float> Model::valid_of(const Clips& c, uint32_t frames) const {
  if (!c.lengths.empty() && c.lengths.size() != c.count)
    VMP_FAIL("lengths lists " + std::to_string(c.lengths.size()) + " clips, count is " + std::to_string(c.count));
  std::vector<float> v(size_t(c.count) * frames, 0.f);
  for (uint32_t b = 0; b < c.count; ++b) {
    const uint32_t len = c.lengths.empty() ? c.frames : c.lengths[b];
    if (len == 0 || len > c.frames) VMP_FAIL("clip " + std::to_string(b) + " has length " + std::to_string(len) + ", frames is " + std::to_string(c.frames));
    std::fill(v.begin() + size_t(b) * frames, v.begin() + size_t(b) * frames + len, 1.f);
  }
  return v;
}

Model::Stage& Model::stage(const std::string& kind, const Clips& c) {
  const auto key = std::make_tuple(kind, c.count, c.frames);
  auto& slot = stages_[key];
  if (slot) return *slot;
  const engine::WeightSource* weights = source(kind);
  if (!weights) VMP_FAIL(kind + ": no weights were given for it (vmp::ModelFiles::" + kind + ")");
  auto s = std::make_unique<Stage>();
  s->graph = stage_graph(kind, c.count, c.frames, motion_cfg_, video_cfg_);
  s->executor = std::make_unique<engine::Executor>(device_, s->graph, *ops_, *weights);
  slot = std::move(s);
  return *slot;
}

Latent Model::encode_motion(const std::vector<float>& motion, const Clips& c) {
  const std::vector<float> valid = valid_of(c, c.frames);
  if (motion.size() != size_t(c.count) * c.frames * motion_cfg_.features)
    VMP_FAIL("encode_motion: motion must hold clips x frames x " + std::to_string(motion_cfg_.features) + " floats");
  std::vector<float> kp(size_t(c.count) * (c.frames + 2), 0.f);
  for (uint32_t b = 0; b < c.count; ++b)
    for (uint32_t t = 0; t < c.frames; ++t) kp[size_t(b) * (c.frames + 2) + 2 + t] = 1.f - valid[size_t(b) * c.frames + t];
  engine::Executor& ex = *stage("motion_encoder", c).executor;
  ex.set_input("x", motion);
  ex.set_input("key_padding", kp);
  ex.run();
  return Latent{ex.output("mu"), ex.output("logvar")};
}

std::vector<float> Model::decode(const std::vector<float>& z, const Clips& c) {
  const std::vector<float> valid = valid_of(c, c.frames);
  if (z.size() != size_t(c.count) * motion_cfg_.d_model)
    VMP_FAIL("decode: z must hold clips x " + std::to_string(motion_cfg_.d_model) + " floats");
  std::vector<float> kp(valid.size());
  for (size_t i = 0; i < kp.size(); ++i) kp[i] = 1.f - valid[i];
  engine::Executor& ex = *stage("motion_generator", c).executor;
  ex.set_input("z", z);
  ex.set_input("key_padding", kp);
  ex.run();
  return finish_motion(ex.output("raw_motion"), valid, c.count, c.frames, motion_cfg_.features, kBetas);
}

std::vector<float> Model::decode(const std::vector<float>& z, const Clips& c, uint32_t batch) {
  if (batch <= c.count) return decode(z, c);
  if (c.count == 0 || z.size() != size_t(c.count) * motion_cfg_.d_model)
    VMP_FAIL("decode: z must hold clips x " + std::to_string(motion_cfg_.d_model) + " floats");
  Clips padded{batch, c.frames, c.lengths.empty() ? std::vector<uint32_t>(c.count, c.frames) : c.lengths};
  std::vector<float> zz = z;
  for (uint32_t i = c.count; i < batch; ++i) {
    zz.insert(zz.end(), z.end() - long(motion_cfg_.d_model), z.end());
    padded.lengths.push_back(padded.lengths.back());
  }
  std::vector<float> motion = decode(zz, padded);
  motion.resize(size_t(c.count) * c.frames * kMotionFeatures);
  return motion;
}

VideoCode Model::encode_video(const std::vector<float>& images, const Clips& c) {
  if (!source("video_encoder")) VMP_FAIL("video_encoder: no weights were given for it (vmp::ModelFiles::video_encoder)");
  const uint32_t S = video_cfg_.image, T = c.frames;
  const size_t frame = video_cfg_.input_floats();
  if (images.size() != size_t(c.count) * T * frame)
    VMP_FAIL(video_cfg_.kind == "landmarks"
                 ? "encode_video: landmark features must be clips x frames x " + std::to_string(frame) + " floats"
                 : "encode_video: images must be clips x frames x " + std::to_string(S) + " x " + std::to_string(S) + " x 3 floats");
  // The encoder's frames are a multiple of 4: pad each clip with blank, invalid frames.
  const uint32_t T4 = (T + 3) / 4 * 4;
  if (T4 > video_cfg_.max_frames)
    VMP_FAIL("encode_video: clips of " + std::to_string(T) + " frames; the encoder takes at most " + std::to_string(video_cfg_.max_frames));
  const std::vector<float> valid = valid_of(c, T4);
  // The largest tensors (the stem's and layer1's outputs) take T4 * S * S * 64 bytes a clip; a binding
  // may not exceed maxStorageBufferRange (128 MiB on lavapipe), so run as many clips at once as fit.
  const uint64_t per_clip = video_cfg_.kind == "landmarks" ? uint64_t(T4) * video_cfg_.d_model * 4 * 16 : uint64_t(T4) * S * S * 64;
  const uint32_t fit = uint32_t(std::max<uint64_t>(1, std::min<uint64_t>(c.count, device_.caps().max_storage_buffer_range / per_clip)));
  VideoCode out;
  for (uint32_t first = 0; first < c.count; first += fit) {
    const uint32_t n = std::min(fit, c.count - first);
    std::vector<float> in(size_t(n) * T4 * frame, 0.f), v(valid.begin() + size_t(first) * T4, valid.begin() + size_t(first + n) * T4),
        kp(v.size());
    for (size_t i = 0; i < kp.size(); ++i) kp[i] = 1.f - v[i];
    // Each clip's frames, then blank (invalid) frames up to T4.
    for (uint32_t b = 0; b < n; ++b)
      std::copy_n(images.begin() + size_t(first + b) * T * frame, size_t(T) * frame, in.begin() + size_t(b) * T4 * frame);
    engine::Executor& ex = *stage("video_encoder", Clips{n, T4, {}}).executor;
    ex.set_input(video_cfg_.input_name(), in);
    ex.set_input("valid", v);
    ex.set_input("key_padding", kp);
    ex.run();
    for (auto [name, dst] : {std::pair{"mu", &out.z.mu}, {"logvar", &out.z.logvar}, {"orient", &out.orient}}) {
      const std::vector<float> part = ex.output(name);
      dst->insert(dst->end(), part.begin(), part.end());
    }
    const std::vector<float> cam = ex.output("cam");
    for (uint32_t b = 0; b < n; ++b)
      out.cam.insert(out.cam.end(), cam.begin() + size_t(b) * T4 * 3, cam.begin() + (size_t(b) * T4 + T) * 3);
  }
  return out;
}

void Model::pose(const std::vector<float>& motion, uint32_t frames, std::vector<float>& joints,
                 std::vector<float>& vertices) {
  if (!body_) VMP_FAIL("pose: no body model was given (vmp::ModelFiles::body)");
  const uint32_t Fm = motion_cfg_.features;
  if (Fm != kBetaOffset + kBetas) VMP_FAIL("pose: the motion has " + std::to_string(Fm) + " features, the body layer takes 157");
  if (motion.size() != size_t(frames) * Fm) VMP_FAIL("pose: motion must hold frames x 157 floats");
  if (!posing_) posing_ = std::make_unique<Body>(device_);
  const kernels::SmplArrays& arrays = body_->arrays;
  if (!posing_->layer || posing_->layer->max_frames() < frames)
    posing_->layer = std::make_unique<kernels::SmplLayer>(device_, posing_->gemm, arrays, frames);
  const uint32_t S4 = kernels::round_up4(arrays.S);
  std::vector<float> rot(size_t(frames) * 24 * 6), betas(size_t(frames) * S4, 0.f), trans(size_t(frames) * 3);
  for (uint32_t f = 0; f < frames; ++f) {
    const float* p = &motion[size_t(f) * Fm];
    std::copy_n(p, 3, &trans[size_t(f) * 3]);
    std::copy_n(p + kRotOffset, 24 * 6, &rot[size_t(f) * 144]);
    std::copy_n(p + kBetaOffset, std::min(kBetas, arrays.S), &betas[size_t(f) * S4]);
  }
  engine::Buffer br(device_, rot.size() * 4), bb(device_, betas.size() * 4), bt(device_, trans.size() * 4);
  device_.upload(br, 0, rot.data(), rot.size() * 4);
  device_.upload(bb, 0, betas.data(), betas.size() * 4);
  device_.upload(bt, 0, trans.data(), trans.size() * 4);
  engine::Stream s(device_);
  posing_->layer->record(s, frames, kernels::RotationInput::rot6d, br.all(), bb.all(), bt.all());
  s.submit_and_wait();
  joints.resize(size_t(frames) * 24 * 3);
  vertices.resize(size_t(frames) * arrays.V * 3);
  device_.download(posing_->layer->joints(), 0, joints.data(), joints.size() * 4);
  device_.download(posing_->layer->vertices(), 0, vertices.data(), vertices.size() * 4);
}

void to_camera(std::vector<float>& motion, const std::vector<float>& orient, const Clips& c) {
  const uint32_t F = kMotionFeatures;
  if (motion.size() != size_t(c.count) * c.frames * F) VMP_FAIL("to_camera: motion must hold clips x frames x 157 floats");
  if (orient.size() != size_t(c.count) * 6) VMP_FAIL("to_camera: orient must hold clips x 6 floats");
  for (uint32_t b = 0; b < c.count; ++b) {
    float R[9];
    rot::rot6d_to_matrix(&orient[size_t(b) * 6], R);
    const uint32_t length = c.lengths.empty() ? c.frames : c.lengths[b];
    rotate_features(&motion[size_t(b) * c.frames * F], length, R);
  }
}

Capture Model::capture(const std::vector<float>& images, const Clips& c) {
  Capture out;
  VideoCode code = encode_video(images, c);
  out.motion = decode(code.z.mu, c);
  to_camera(out.motion, code.orient, c);
  out.cam = std::move(code.cam);
  out.orient = std::move(code.orient);
  if (body_) pose(out.motion, c.count * c.frames, out.joints, out.vertices);
  return out;
}

}  // namespace vmp
