// SPDX-License-Identifier: MIT
#include "vmp/motion.h"

#include <nlohmann/json.hpp>

#include "engine/error.h"
#include "vmp/transformer.h"

namespace vmp {

MotionConfig MotionConfig::from_json(const std::string& text) {
  MotionConfig c;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    VMP_FAIL(std::string("model config is not valid JSON: ") + e.what());
  }
  auto get = [&](const char* key, uint32_t& v) {
    if (j.contains(key)) v = j[key].get<uint32_t>();
  };
  get("features", c.features);
  get("d_model", c.d_model);
  get("heads", c.heads);
  get("ff", c.ff);
  get("layers", c.layers);
  if (c.d_model % c.heads || (c.d_model / c.heads) % 4) VMP_FAIL("model config: d_model must split into heads of a multiple of 4");
  return c;
}

MotionEncoderOutputs add_motion_encoder(engine::Graph& g, engine::TensorId x, engine::TensorId key_padding,
                                        const MotionConfig& c) {
  const auto& xd = g.desc(x);
  if (xd.shape.size() != 3 || xd.shape[2] != c.features) VMP_FAIL("motion encoder: x must be [B, T, features]");
  const uint32_t B = xd.shape[0], T = xd.shape[1], C = c.d_model;
  if (g.desc(key_padding).shape != std::vector<uint32_t>{B, T + 2})
    VMP_FAIL("motion encoder: key_padding must be [B, T + 2]");
  const engine::TensorId h = g.tensor("encoder.embedded", {B, T, C});
  g.add("linear", {x, g.weight("skel_embedding.weight", {C, c.features}), g.weight("skel_embedding.bias", {C})}, {h},
        {}, "skel_embedding");
  const engine::TensorId with_sigma = g.tensor("encoder.with_sigma", {B, T + 1, C});
  g.add("prepend", {g.weight("sigma_token", {C}), h}, {with_sigma}, {}, "sigma_token");
  const engine::TensorId seq = g.tensor("encoder.tokens", {B, T + 2, C});
  g.add("prepend", {g.weight("mu_token", {C}), with_sigma}, {seq}, {}, "mu_token");
  engine::TensorId y = g.tensor("encoder.positioned", {B, T + 2, C});
  g.add("add_positional", {seq}, {y}, {}, "positional");
  EncoderLayerConfig lc;
  lc.batch = B;
  lc.tokens = T + 2;
  lc.d_model = C;
  lc.heads = c.heads;
  lc.ff = c.ff;
  lc.eps = c.eps;
  for (uint32_t l = 0; l < c.layers; ++l)
    y = add_encoder_layer(g, y, "encoder.layers." + std::to_string(l), lc, &key_padding);
  MotionEncoderOutputs out{g.tensor("mu", {B, 1, C}), g.tensor("logvar", {B, 1, C})};
  engine::Attributes first, second;
  first.numbers["start"] = 0;
  second.numbers["start"] = 1;
  g.add("rows", {y}, {out.mu}, first, "mu");
  g.add("rows", {y}, {out.logvar}, second, "logvar");
  return out;
}

}  // namespace vmp
