// SPDX-License-Identifier: MIT
// The model configs: named sizes, and the JSON a weight file carries in its metadata (read and written).
#include <nlohmann/json.hpp>

#include "engine/error.h"
#include "vmp/model/config_json.h"
#include "vmp/model/motion_vae.h"
#include "vmp/model/video_encoder.h"

namespace vmp {

namespace {

// Attention kernels take heads of a multiple of 4 channels.
void check_heads(uint32_t d_model, uint32_t heads, const char* what) {
  if (heads == 0 || d_model % heads || (d_model / heads) % 4)
    VMP_FAIL(std::string(what) + ": d_model must split into heads of a multiple of 4");
}

}  // namespace

MotionConfig MotionConfig::from_json(const std::string& text) {
  MotionConfig c;
  const ConfigJson j(text, "model config");
  j.get("features", c.features);
  j.get("d_model", c.d_model);
  j.get("heads", c.heads);
  j.get("ff", c.ff);
  j.get("layers", c.layers);
  j.get("mapping_layers", c.mapping_layers);
  j.get("frames", c.frames);
  if (c.frames == 0) VMP_FAIL("model config: frames must be at least 1");
  check_heads(c.d_model, c.heads, "model config");
  return c;
}

MotionConfig MotionConfig::tiny() {
  MotionConfig c;
  c.d_model = 32;
  c.ff = 48;
  c.layers = 2;
  return c;
}

std::string MotionConfig::to_json() const {
  return nlohmann::json{{"features", features}, {"d_model", d_model}, {"heads", heads}, {"ff", ff},
                        {"layers", layers}, {"mapping_layers", mapping_layers}, {"frames", frames}}
      .dump();
}

VideoEncoderConfig VideoEncoderConfig::tiny() {
  VideoEncoderConfig c;
  c.image = 64;
  c.width = 8;
  c.head = {8, 16, 32, 64};
  c.d_model = 32;
  c.heads = 4;
  c.blocks = 2;
  c.max_frames = 8;
  c.frames = 8;
  return c;
}

VideoEncoderConfig VideoEncoderConfig::from_json(const std::string& text) {
  VideoEncoderConfig c;
  const ConfigJson j(text, "video encoder config");
  j.get("kind", c.kind);
  if (c.kind != "image" && c.kind != "keypoints" && c.kind != "landmarks")
    VMP_FAIL("video encoder config: kind must be image, keypoints or landmarks, not '" + c.kind + "'");
  j.get("joints", c.joints);
  j.get("beta", c.beta);
  if (c.joints == 0 || !(c.beta > 0)) VMP_FAIL("video encoder config: joints and beta must be positive");
  j.get("landmarks", c.landmarks);
  if (c.landmarks == 0 || c.landmarks > 4096) VMP_FAIL("video encoder config: landmarks must be 1..4096");
  j.get("image", c.image);
  j.get("width", c.width);
  j.get("d_model", c.d_model);
  j.get("heads", c.heads);
  j.get("blocks", c.blocks);
  j.get("max_frames", c.max_frames);
  std::vector<uint32_t> head(c.head.begin(), c.head.end());
  j.get("head", head);
  if (head.size() != 4) VMP_FAIL("video encoder config: head must list 4 widths");
  std::copy(head.begin(), head.end(), c.head.begin());
  if (c.image % 32) VMP_FAIL("video encoder config: image must be a multiple of 32");
  check_heads(c.d_model, c.heads, "video encoder config");
  c.frames = c.max_frames;
  return c;
}

std::string VideoEncoderConfig::to_json() const {
  nlohmann::json j{{"image", image},     {"width", width}, {"head", head},          {"d_model", d_model},
                   {"heads", heads},     {"blocks", blocks}, {"max_frames", max_frames}};
  if (kind == "keypoints") j.update({{"kind", kind}, {"joints", joints}, {"beta", beta}});
  if (kind == "landmarks") j.update({{"kind", kind}, {"landmarks", landmarks}});
  return j.dump();
}

}  // namespace vmp
