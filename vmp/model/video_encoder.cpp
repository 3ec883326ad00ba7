// SPDX-License-Identifier: MIT
#include "vmp/model/video_encoder.h"

#include <algorithm>
#include <vector>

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

HrnetConfig VideoEncoderConfig::backbone() const {
  HrnetConfig h;
  h.branches_only = kind == "keypoints";
  h.batch = clips * frames;
  h.height = h.width_px = image;
  h.width = width;
  h.head = head;
  h.prefix = "backbone";
  return h;
}

std::vector<uint32_t> VideoEncoderConfig::input_shape(uint32_t count) const {
  if (kind == "landmarks") return {count, landmarks * 6};
  return {count, image, image, 3};
}

size_t VideoEncoderConfig::input_floats() const {
  return kind == "landmarks" ? size_t(landmarks) * 6 : size_t(image) * image * 3;
}

namespace {

// Embed (Linear in -> d, GELU, Linear d -> d) of one vector a frame [F, in]: the lifters' token [F, 1, d].
engine::TensorId add_frame_embedding(engine::Graph& g, engine::TensorId x, const VideoEncoderConfig& c) {
  const uint32_t F = g.desc(x).shape[0], in = g.desc(x).shape[1], d = c.d_model;
  engine::Attributes gelu;
  gelu.strings["act"] = "gelu";
  const engine::TensorId hidden = g.tensor("embed.hidden", {F, d});
  g.add("linear", {x, g.weight("embed.fc1.weight", {d, in}), g.weight("embed.fc1.bias", {d})}, {hidden}, gelu, "embed.fc1");
  const engine::TensorId token = g.tensor("embed.token", {F, 1, d});
  g.add("linear", {hidden, g.weight("embed.fc2.weight", {d, d}), g.weight("embed.fc2.bias", {d})}, {token}, {}, "embed.fc2");
  return token;
}

// The keypoint lifter's token a frame (model.KeypointVideoEncoder): KeypointHead's heatmaps from stage 4's
// branches, their soft-argmax joints relative to the pelvis, embedded: [F, 1, d].
engine::TensorId add_keypoint_token(engine::Graph& g, const HrnetFeatures& f, const VideoEncoderConfig& c) {
  const uint32_t F = c.clips * c.frames, J = c.joints;
  const auto& b0 = g.desc(f.branches[0]);
  const uint32_t H = b0.shape[1], W = b0.shape[2];
  engine::TensorId cat = f.branches[0];
  uint32_t channels = b0.shape[3];
  for (int i = 1; i < 4; ++i) {
    const uint32_t ci = g.desc(f.branches[i]).shape[3];
    const engine::TensorId up = g.tensor("keypoints.up" + std::to_string(i), {F, H, W, ci});
    g.add("upsample_bilinear", {f.branches[i]}, {up}, {}, "keypoints.up" + std::to_string(i));
    const engine::TensorId joined = g.tensor("keypoints.cat" + std::to_string(i), {F, H, W, channels + ci});
    g.add("concat_last", {cat, up}, {joined}, {}, "keypoints.cat" + std::to_string(i));
    cat = joined;
    channels += ci;
  }
  engine::Attributes fuse;
  fuse.numbers = {{"stride", 1}, {"pad", 0}, {"bias", 1}, {"bn", 1}};
  fuse.strings["act"] = "relu";
  const engine::TensorId fused = g.tensor("keypoints.fused", {F, H, W, channels});
  std::vector<engine::TensorId> in = {cat, g.weight("keypoints.fuse.0.weight", {channels, channels, 1, 1}),
                                      g.weight("keypoints.fuse.0.bias", {channels})};
  for (const char* p : {".weight", ".bias", ".running_mean", ".running_var"})
    in.push_back(g.weight(std::string("keypoints.fuse.1") + p, {channels}));
  g.add("conv2d", in, {fused}, fuse, "keypoints.fuse");
  engine::Attributes out;
  out.numbers = {{"stride", 1}, {"pad", 0}, {"bias", 1}};
  const engine::TensorId maps = g.tensor("keypoints.maps", {F, H, W, J});
  g.add("conv2d", {fused, g.weight("keypoints.out.weight", {J, channels, 1, 1}), g.weight("keypoints.out.bias", {J})},
        {maps}, out, "keypoints.out");
  engine::Attributes soft;
  soft.numbers = {{"beta", c.beta}, {"relative", 1}};
  const engine::TensorId joints = g.tensor("keypoints.joints", {F, 2 * J});
  g.add("heatmap_keypoints", {maps}, {joints}, soft, "keypoints.joints");
  return add_frame_embedding(g, joints, c);
}

}  // namespace

VideoEncoderOutputs add_video_encoder(engine::Graph& g, engine::TensorId images, engine::TensorId valid,
                                      engine::TensorId key_padding, const VideoEncoderConfig& c) {
  if (c.frames == 0 || c.frames > c.max_frames) VMP_FAIL("video encoder: frames must be 1..max_frames");
  if (c.frames % 4) VMP_FAIL("video encoder: frames must be a multiple of 4 (pad the clip and mark the padding invalid)");
  const bool lifter = c.kind == "keypoints" || c.kind == "landmarks";
  const uint32_t F = c.clips * c.frames, d = c.d_model, P = lifter ? 1 : 49, levels_n = lifter ? 1 : 3;
  if (g.desc(images).shape != c.input_shape(F)) VMP_FAIL("video encoder: the input's shape does not match the config");
  std::vector<engine::TensorId> parts = {g.weight("cls_token", {d})};
  HrnetFeatures f{};
  if (c.kind == "landmarks") {
    parts.push_back(add_frame_embedding(g, images, c));
  } else {
    f = add_hrnet(g, images, c.backbone());
    if (lifter) parts.push_back(add_keypoint_token(g, f, c));
  }
  const engine::TensorId levels[3] = {f.f8, f.f16, f.f32};
  for (int i = 0; i < 3 && !lifter; ++i) {
    const std::string p = "proj." + std::to_string(i);
    const uint32_t cl = c.head[i + 1] * 4;
    const engine::TensorId pooled = g.tensor(p + ".pooled", {F, 7, 7, cl});
    g.add("avgpool", {levels[i]}, {pooled}, {}, p + ".pool");
    engine::Attributes a;
    a.numbers = {{"stride", 1}, {"pad", 0}, {"bias", 1}};
    const engine::TensorId tokens = g.tensor(p + ".tokens", {F, 7, 7, d});
    g.add("conv2d", {pooled, g.weight(p + ".weight", {d, cl, 1, 1}), g.weight(p + ".bias", {d})}, {tokens}, a, p);
    parts.push_back(tokens);
  }
  const engine::TensorId x0 = g.tensor("video.tokens", {F, 1 + levels_n * P, d});
  g.add("concat_tokens", parts, {x0}, {}, "video.tokens");
  engine::Attributes frames;
  frames.numbers["frames"] = c.frames;
  engine::TensorId x = g.tensor("video.embedded", {F, 1 + levels_n * P, d});
  g.add("add_video_embeddings",
        {x0, g.weight("level_embed", {levels_n, d}), g.weight("pos_embed", {P, d}), g.weight("temp_embed", {c.max_frames, d})},
        {x}, frames, "video.embeddings");
  SteBlockConfig sc;
  sc.frames = c.frames;
  sc.heads = c.heads;
  for (uint32_t b = 0; b < c.blocks; ++b) x = add_ste_block(g, x, "blocks." + std::to_string(b), sc, &key_padding);
  const engine::TensorId cls = g.tensor("video.cls", {F, 1, d});
  g.add("rows", {x}, {cls}, {}, "video.cls");
  engine::Attributes ln;
  ln.numbers["eps"] = 1e-6;
  VideoEncoderOutputs o;
  o.embedding = g.tensor("video.e", {F, 1, d});
  g.add("layernorm", {cls, g.weight("norm.weight", {d}), g.weight("norm.bias", {d})}, {o.embedding}, ln, "norm");
  const engine::TensorId mean = g.tensor("video.e_mean", {c.clips, d});
  g.add("masked_mean", {o.embedding, valid}, {mean}, frames, "video.e_mean");
  o.mu = g.tensor("mu", {c.clips, d});
  o.logvar = g.tensor("logvar", {c.clips, d});
  o.cam = g.tensor("cam", {F, 3});
  g.add("linear", {mean, g.weight("mu.weight", {d, d}), g.weight("mu.bias", {d})}, {o.mu}, {}, "mu");
  g.add("linear", {mean, g.weight("logvar.weight", {d, d}), g.weight("logvar.bias", {d})}, {o.logvar}, {}, "logvar");
  g.add("linear", {o.embedding, g.weight("cam.weight", {3, d}), g.weight("cam.bias", {3})}, {o.cam}, {}, "cam");
  o.orient = g.tensor("orient", {c.clips, 6});
  g.add("linear", {mean, g.weight("orient.weight", {6, d}), g.weight("orient.bias", {6})}, {o.orient}, {}, "orient");
  return o;
}

}  // namespace vmp
