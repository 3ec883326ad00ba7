// SPDX-License-Identifier: MIT
#include "vmp/model/transformer.h"

namespace vmp {

engine::TensorId add_encoder_layer(engine::Graph& g, engine::TensorId x, const std::string& p,
                                   const EncoderLayerConfig& c, const engine::TensorId* mask) {
  const uint32_t B = c.batch, T = c.tokens, C = c.d_model;
  auto t = [&](const std::string& name, uint32_t width) { return g.tensor(p + "." + name, {B, T, width}); };
  auto w = [&](const std::string& name, std::vector<uint32_t> shape) { return g.weight(p + "." + name, std::move(shape)); };
  engine::Attributes residual;
  residual.numbers["residual"] = 1;

  const engine::TensorId qkv = t("qkv", 3 * C);
  g.add("linear", {x, w("self_attn.in_proj_weight", {3 * C, C}), w("self_attn.in_proj_bias", {3 * C})}, {qkv}, {},
        p + ".in_proj");
  const engine::TensorId att = t("attn", C);
  engine::Attributes heads;
  heads.numbers["heads"] = c.heads;
  std::vector<engine::TensorId> att_in = {qkv};
  if (mask) att_in.push_back(*mask);
  g.add("attention", att_in, {att}, heads, p + ".attention");
  const engine::TensorId sa = t("sa_residual", C);
  g.add("linear", {att, w("self_attn.out_proj.weight", {C, C}), w("self_attn.out_proj.bias", {C}), x}, {sa}, residual,
        p + ".out_proj");
  engine::Attributes eps;
  eps.numbers["eps"] = c.eps;
  const engine::TensorId x1 = t("norm1", C);
  g.add("layernorm", {sa, w("norm1.weight", {C}), w("norm1.bias", {C})}, {x1}, eps, p + ".norm1");
  const engine::TensorId h = t("ff_hidden", c.ff);
  engine::Attributes gelu;
  gelu.strings["act"] = "gelu";
  g.add("linear", {x1, w("linear1.weight", {c.ff, C}), w("linear1.bias", {c.ff})}, {h}, gelu, p + ".linear1");
  const engine::TensorId ff = t("ff_residual", C);
  g.add("linear", {h, w("linear2.weight", {C, c.ff}), w("linear2.bias", {C}), x1}, {ff}, residual, p + ".linear2");
  const engine::TensorId out = t("out", C);
  g.add("layernorm", {ff, w("norm2.weight", {C}), w("norm2.bias", {C})}, {out}, eps, p + ".norm2");
  return out;
}

}  // namespace vmp
