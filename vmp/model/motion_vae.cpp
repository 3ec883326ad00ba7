// SPDX-License-Identifier: MIT
#include "vmp/model/motion_vae.h"

#include <algorithm>
#include <cmath>

#include "engine/error.h"
#include "vmp/model/transformer.h"

namespace vmp {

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

MotionGeneratorOutputs add_motion_generator(engine::Graph& g, engine::TensorId z, engine::TensorId key_padding,
                                            const MotionConfig& c) {
  const uint32_t C = c.d_model;
  const auto& zd = g.desc(z);
  if (zd.shape.size() != 2 || zd.shape[1] != C) VMP_FAIL("generator: z must be [B, d_model]");
  const uint32_t B = zd.shape[0];
  const auto& kd = g.desc(key_padding);
  if (kd.shape.size() != 2 || kd.shape[0] != B) VMP_FAIL("generator: key_padding must be [B, T]");
  const uint32_t T = kd.shape[1];
  auto w_ = [&](const std::string& n, std::vector<uint32_t> s) { return g.weight(n, std::move(s)); };

  // Mapping: normalize_2nd_moment, then FC layers with lrelu 0.2 x sqrt(2). StyleGAN's
  // lrelu(x (lr W / sqrt(n))^T + lr b) sqrt(2) equals lrelu(x W^T / sqrt(n) + b) lr sqrt(2), since lrelu is
  // positively homogeneous: the weight gain becomes the GEMM's alpha and lr the activation's gain.
  engine::TensorId x = g.tensor("mapping.normalized", {B, C});
  engine::Attributes rms;
  rms.strings["mode"] = "rms";
  rms.numbers["eps"] = 1e-8;
  g.add("layernorm", {z}, {x}, rms, "mapping.normalize_2nd_moment");
  for (uint32_t i = 0; i < c.mapping_layers; ++i) {
    const std::string p = "mapping.fc" + std::to_string(i);
    engine::Attributes a;
    a.strings["act"] = "leaky";
    a.numbers = {{"slope", 0.2}, {"gain", c.mapping_lr * std::sqrt(2.0)}, {"alpha", 1.0 / std::sqrt(double(C))}};
    const engine::TensorId y = g.tensor(p + ".out", {B, C});
    g.add("linear", {x, w_(p + ".weight", {C, C}), w_(p + ".bias", {C})}, {y}, a, p);
    x = y;
  }
  const engine::TensorId w = x;

  engine::TensorId h = g.tensor("generator.queries", {B, T, C});
  g.add("positional_queries", {}, {h}, {}, "time_queries");
  engine::Attributes residual, heads, gelu, adain;
  residual.numbers["residual"] = 1;
  heads.numbers["heads"] = c.heads;
  gelu.strings["act"] = "gelu";
  adain.strings["mode"] = "adain";
  adain.numbers = {{"eps", c.eps}, {"residual", 1}};
  for (uint32_t l = 0; l < c.layers; ++l) {
    const std::string p = "layers." + std::to_string(l);
    auto t = [&](const std::string& n, uint32_t width) { return g.tensor(p + "." + n, {B, T, width}); };
    auto norm = [&](const std::string& name, engine::TensorId sum_in, engine::TensorId residual_in) {
      const engine::TensorId mod = g.tensor(p + "." + name + ".mod", {B, 2 * C});
      g.add("linear", {w, w_(p + "." + name + ".affine.weight", {2 * C, C}), w_(p + "." + name + ".affine.bias", {2 * C})},
            {mod}, {}, p + "." + name + ".affine");
      const engine::TensorId y = t(name, C);
      g.add("layernorm", {sum_in, mod, residual_in}, {y}, adain, p + "." + name);
      return y;
    };
    // Self-attention over the time queries, key-padding masked.
    const engine::TensorId qkv = t("qkv", 3 * C);
    g.add("linear", {h, w_(p + ".self_attn.in_proj_weight", {3 * C, C}), w_(p + ".self_attn.in_proj_bias", {3 * C})},
          {qkv}, {}, p + ".self_attn.in_proj");
    const engine::TensorId sa = t("self_attn", C);
    g.add("attention", {qkv, key_padding}, {sa}, heads, p + ".self_attn");
    const engine::TensorId sa_out = t("self_attn.out", C);
    g.add("linear", {sa, w_(p + ".self_attn.out_proj.weight", {C, C}), w_(p + ".self_attn.out_proj.bias", {C})},
          {sa_out}, {}, p + ".self_attn.out_proj");
    h = norm("norm1", sa_out, h);
    // Cross-attention to w as the one memory token: a softmax over one key is 1 for every query, so each
    // head's output is that token's value whatever the query, and the block's output is out_proj(v(w)),
    // one row a clip that the norm adds to each of its tokens (layernorm's [B, 1, C] residual). Exact, and
    // the queries' projection and the attention are not computed at all (they were a quarter of the
    // generator's time on lavapipe).
    engine::Attributes v_rows;
    v_rows.numbers = {{"row_start", 2 * C}, {"rows", C}};
    const engine::TensorId ipw = w_(p + ".multihead_attn.in_proj_weight", {3 * C, C});
    const engine::TensorId ipb = w_(p + ".multihead_attn.in_proj_bias", {3 * C});
    const engine::TensorId v = g.tensor(p + ".cross_v", {B, 1, C});
    g.add("linear", {w, ipw, ipb}, {v}, v_rows, p + ".multihead_attn.v");
    const engine::TensorId ca_out = g.tensor(p + ".cross_attn.out", {B, 1, C});
    g.add("linear", {v, w_(p + ".multihead_attn.out_proj.weight", {C, C}), w_(p + ".multihead_attn.out_proj.bias", {C})},
          {ca_out}, {}, p + ".multihead_attn.out_proj");
    h = norm("norm2", h, ca_out);
    // Feed-forward.
    const engine::TensorId f1 = t("ff_hidden", c.ff);
    g.add("linear", {h, w_(p + ".linear1.weight", {c.ff, C}), w_(p + ".linear1.bias", {c.ff})}, {f1}, gelu, p + ".linear1");
    const engine::TensorId f2 = t("ff_out", C);
    g.add("linear", {f1, w_(p + ".linear2.weight", {C, c.ff}), w_(p + ".linear2.bias", {C})}, {f2}, {}, p + ".linear2");
    h = norm("norm3", f2, h);
  }
  const engine::TensorId raw = g.tensor("raw_motion", {B, T, c.features});
  g.add("linear", {h, w_("final.weight", {c.features, C}), w_("final.bias", {c.features})}, {raw}, {}, "final");
  return MotionGeneratorOutputs{w, raw};
}

std::vector<float> finish_motion(const std::vector<float>& raw, const std::vector<float>& valid, uint32_t B, uint32_t T,
                                 uint32_t F, uint32_t betas) {
  if (raw.size() != size_t(B) * T * F || valid.size() != size_t(B) * T || betas > F)
    VMP_FAIL("finish_motion: sizes do not match");
  std::vector<float> out(raw.size(), 0.f);
  for (uint32_t b = 0; b < B; ++b) {
    std::vector<double> mean(betas, 0.0);
    double n = 0;
    for (uint32_t t = 0; t < T; ++t)
      if (valid[b * T + t] > 0.5f) {
        n += 1;
        for (uint32_t k = 0; k < betas; ++k) mean[k] += raw[(size_t(b) * T + t) * F + F - betas + k];
      }
    for (uint32_t t = 0; t < T; ++t) {
      if (valid[b * T + t] <= 0.5f) continue;
      float* o = &out[(size_t(b) * T + t) * F];
      const float* r = &raw[(size_t(b) * T + t) * F];
      for (uint32_t k = 0; k + betas < F; ++k) o[k] = r[k];
      for (uint32_t k = 0; k < betas; ++k) o[F - betas + k] = static_cast<float>(mean[k] / std::max(n, 1.0));
    }
  }
  return out;
}

}  // namespace vmp
