// SPDX-License-Identifier: MIT
// The video encoder's transformer part (docs/MODEL.md §5-6): MAED's spatial-temporal blocks in
// "parallel" mode, as graph builders with vmp/reference/model.py's parameter names.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/graph.h"
#include "vmp/model/hrnet.h"

namespace vmp {

struct SteBlockConfig {
  uint32_t frames = 16, heads = 8, mlp_ratio = 4;
  double eps = 1e-6;
};

// x [B*T, N, C] (the frames of a clip contiguous); key_padding [B, T] (1 = a padded frame) or null.
// Weights `<prefix>.norm1.*`, `.attn.qkv.*`, `.attn.ts_attn.*`, `.attn.proj.*`, `.norm2.*`,
// `.mlp.fc1.*`, `.mlp.fc2.*` ("" prefix: the names without it).
engine::TensorId add_ste_block(engine::Graph& g, engine::TensorId x, const std::string& prefix, const SteBlockConfig& cfg,
                               const engine::TensorId* key_padding = nullptr);

// The whole video encoder (docs/MODEL.md §6.5, vmp/reference/model.py VideoEncoder): HRNet
// features at 1/8, 1/16, 1/32 pooled to 7x7 and projected to d, a cls token in front (148 tokens
// a frame), learned level/position/time embeddings, STE blocks, LayerNorm of the cls token; from it
// the clip's latent (mu, logvar) and camera rotation (orient), and each frame's camera.
//
// kind "keypoints" (vmp/reference/model.py KeypointVideoEncoder) has the same outputs from one token a
// frame instead of 147: HRNet's stage-4 branches through HRNetV2's pose head (bilinear to the finest
// branch, concatenated, 1x1 conv + BN + ReLU, 1x1 conv to one map per joint), soft-argmax joints
// relative to the pelvis, embedded (Linear, GELU, Linear); then the same cls token, embeddings, STE
// blocks and heads.
//
// kind "landmarks" (vmp/reference/model.py LandmarkVideoEncoder) has no backbone: its input is each frame's
// BlazePose landmark features [B*T, landmarks * 6] (per landmark u, v in the person's box, world x, y, z,
// visibility; vmp/landmarks/landmark_features.h), embedded as the keypoints are; then the same token stack.
struct VideoEncoderConfig {
  std::string kind = "image";                    // "image" (MAED's tokens), "keypoints" or "landmarks" (lifters)
  uint32_t joints = 24;                          // keypoints: heatmaps, one per SMPL joint
  float beta = 20.f;                             // keypoints: soft-argmax sharpness
  uint32_t landmarks = 33;                       // landmarks: points a frame (6 features each)
  uint32_t clips = 1, frames = 16, image = 224;  // B, T, square input side (a multiple of 32)
  uint32_t width = 32;                           // HRNet width
  std::array<uint32_t, 4> head{32, 64, 128, 256};
  uint32_t d_model = 256, heads = 8, blocks = 4, max_frames = 16;
  static VideoEncoderConfig base() { return {}; }
  // vmp/reference/model.py VIDEO_TINY: every op of the base model, small enough for tests.
  static VideoEncoderConfig tiny();
  // From the JSON in a safetensors file's __metadata__["config"] (keys as model.py's VIDEO_* dicts;
  // missing keys keep the base values). clips and frames are left as they are.
  static VideoEncoderConfig from_json(const std::string& json);
  std::string to_json() const;  // what from_json reads back
  HrnetConfig backbone() const;
  // The per-frame input: "images" [image, image, 3] normalised RGB, or for kind landmarks "landmarks"
  // [landmarks * 6]; its name, its shape for F frames, and its floats a frame.
  const char* input_name() const { return kind == "landmarks" ? "landmarks" : "images"; }
  std::vector<uint32_t> input_shape(uint32_t count) const;
  size_t input_floats() const;
};

struct VideoEncoderOutputs {
  engine::TensorId mu, logvar;  // [B, d]: the clip's latent distribution
  engine::TensorId cam;         // [B*T, 3]: weak-perspective camera per frame
  engine::TensorId embedding;   // [B*T, 1, d]: the per-frame embedding e_t
  engine::TensorId orient;      // [B, 6]: the clip's camera rotation in 6D (docs/MODEL.md D11)
};

// images [B*T, image, image, 3] (normalised RGB, a clip's frames contiguous; kind landmarks: the
// features [B*T, landmarks * 6]); valid [B, T] (1 = a
// real frame) and key_padding [B, T] (its complement, 1 = padding). T must be a multiple of 4.
VideoEncoderOutputs add_video_encoder(engine::Graph& g, engine::TensorId images, engine::TensorId valid,
                                      engine::TensorId key_padding, const VideoEncoderConfig& cfg);

}  // namespace vmp
