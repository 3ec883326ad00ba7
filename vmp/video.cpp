// SPDX-License-Identifier: MIT
#include "vmp/video.h"

#include "engine/error.h"

namespace vmp {

engine::TensorId add_ste_block(engine::Graph& g, engine::TensorId x, const std::string& prefix, const SteBlockConfig& c,
                               const engine::TensorId* key_padding) {
  const auto& xd = g.desc(x);
  if (xd.shape.size() != 3 || xd.shape[0] % c.frames) VMP_FAIL("ste block: x must be [B*T, N, C]");
  const uint32_t F = xd.shape[0], N = xd.shape[1], C = xd.shape[2], B = F / c.frames;
  const std::string p = prefix.empty() ? "" : prefix + ".";
  auto t = [&](const std::string& n, uint32_t w) { return g.tensor(p + "ste." + n, {F, N, w}); };
  auto w_ = [&](const std::string& n, std::vector<uint32_t> s) { return g.weight(p + n, std::move(s)); };
  engine::Attributes ln, heads, temporal, gelu, residual;
  ln.numbers["eps"] = c.eps;
  heads.numbers["heads"] = c.heads;
  temporal.numbers = {{"heads", c.heads}, {"frames", c.frames}};
  gelu.strings["act"] = "gelu";
  residual.numbers["residual"] = 1;

  const engine::TensorId h = t("norm1", C);
  g.add("layernorm", {x, w_("norm1.weight", {C}), w_("norm1.bias", {C})}, {h}, ln, p + "norm1");
  const engine::TensorId qkv = t("qkv", 3 * C);
  g.add("linear", {h, w_("attn.qkv.weight", {3 * C, C}), w_("attn.qkv.bias", {3 * C})}, {qkv}, {}, p + "attn.qkv");
  const engine::TensorId xs = t("spatial", C), xt = t("temporal", C);
  g.add("attention", {qkv}, {xs}, heads, p + "attn.spatial");
  std::vector<engine::TensorId> tin = {qkv};
  if (key_padding) {
    if (g.desc(*key_padding).shape != std::vector<uint32_t>{B, c.frames}) VMP_FAIL("ste block: key_padding must be [B, T]");
    tin.push_back(*key_padding);
  }
  g.add("temporal_attention", tin, {xt}, temporal, p + "attn.temporal");
  // The gate: the token means of both, side by side, through ts_attn.
  const engine::TensorId ms = g.tensor(p + "ste.spatial_mean", {F, C}), mt = g.tensor(p + "ste.temporal_mean", {F, C});
  g.add("token_mean", {xs}, {ms}, {}, p + "attn.spatial_mean");
  g.add("token_mean", {xt}, {mt}, {}, p + "attn.temporal_mean");
  const engine::TensorId both = g.tensor(p + "ste.means", {F, 2 * C});
  g.add("concat_last", {ms, mt}, {both}, {}, p + "attn.means");
  const engine::TensorId gate = g.tensor(p + "ste.gate", {F, 2 * C});
  g.add("linear", {both, w_("attn.ts_attn.weight", {2 * C, 2 * C}), w_("attn.ts_attn.bias", {2 * C})}, {gate}, {},
        p + "attn.ts_attn");
  const engine::TensorId mixed = t("mixed", C);
  g.add("gate_mix", {xs, xt, gate}, {mixed}, {}, p + "attn.mix");
  const engine::TensorId x1 = t("attn_residual", C);
  g.add("linear", {mixed, w_("attn.proj.weight", {C, C}), w_("attn.proj.bias", {C}), x}, {x1}, residual, p + "attn.proj");
  const engine::TensorId h2 = t("norm2", C);
  g.add("layernorm", {x1, w_("norm2.weight", {C}), w_("norm2.bias", {C})}, {h2}, ln, p + "norm2");
  const uint32_t hidden = C * c.mlp_ratio;
  const engine::TensorId f1 = t("mlp_hidden", hidden);
  g.add("linear", {h2, w_("mlp.fc1.weight", {hidden, C}), w_("mlp.fc1.bias", {hidden})}, {f1}, gelu, p + "mlp.fc1");
  const engine::TensorId out = t("out", C);
  g.add("linear", {f1, w_("mlp.fc2.weight", {C, hidden}), w_("mlp.fc2.bias", {C}), x1}, {out}, residual, p + "mlp.fc2");
  return out;
}

}  // namespace vmp
