// SPDX-License-Identifier: MIT
#include "vmp/model/hrnet.h"

#include <algorithm>
#include <vector>

#include "engine/error.h"

namespace vmp {
namespace {

struct Builder {
  engine::Graph& g;
  uint32_t N;
  double flops = 0;
  int serial = 0;
  std::string prefix;  // "" or "<name>." before every parameter name

  const engine::TensorDesc& d(engine::TensorId t) const { return g.desc(t); }

  // conv (+ folded BN) (+ residual) (+ ReLU). `conv_name` is the conv's parameter prefix, `bn_name`
  // the BN's, both below the config's prefix.
  engine::TensorId conv(engine::TensorId x, const std::string& conv_name, const std::string& bn_name, uint32_t cout,
                        uint32_t k, uint32_t stride, bool relu, const engine::TensorId* residual = nullptr,
                        bool relu_after_residual = true, bool bias = false) {
    const std::string name = prefix + conv_name, bn = prefix + bn_name;
    const auto& xd = d(x);
    const uint32_t H = xd.shape[1], W = xd.shape[2], cin = xd.shape[3], pad = k / 2;
    const uint32_t Ho = (H + 2 * pad - k) / stride + 1, Wo = (W + 2 * pad - k) / stride + 1;
    std::vector<engine::TensorId> in = {x, g.weight(name + ".weight", {cout, cin, k, k})};
    engine::Attributes a;
    a.numbers = {{"stride", stride}, {"pad", pad}, {"bn", 1}};
    if (bias) {
      in.push_back(g.weight(name + ".bias", {cout}));
      a.numbers["bias"] = 1;
    }
    for (const char* p : {".weight", ".bias", ".running_mean", ".running_var"}) in.push_back(g.weight(bn + p, {cout}));
    if (residual) {
      in.push_back(*residual);
      a.numbers["residual"] = 1;
      a.numbers["act_after_residual"] = relu_after_residual ? 1 : 0;
    }
    if (relu) a.strings["act"] = "relu";
    const engine::TensorId y = g.tensor(name + ".out" + std::to_string(serial++), {N, Ho, Wo, cout});
    g.add("conv2d", in, {y}, a, name);
    flops += 2.0 * N * Ho * Wo * cout * cin * k * k;
    return y;
  }

  engine::TensorId add(engine::TensorId a, engine::TensorId b, bool relu, const std::string& name) {
    engine::Attributes at;
    if (relu) at.strings["act"] = "relu";
    const engine::TensorId y = g.tensor(name + ".sum" + std::to_string(serial++), d(a).shape);
    g.add("upsample_add", {a, b}, {y}, at, name);
    return y;
  }

  engine::TensorId basic_block(engine::TensorId x, const std::string& p) {
    const uint32_t c = d(x).shape[3];
    const engine::TensorId y = conv(x, p + ".conv1", p + ".bn1", c, 3, 1, true);
    return conv(y, p + ".conv2", p + ".bn2", c, 3, 1, true, &x);
  }

  engine::TensorId bottleneck(engine::TensorId x, const std::string& p, uint32_t planes) {
    const uint32_t cin = d(x).shape[3];
    engine::TensorId shortcut = x;
    if (cin != planes * 4) shortcut = conv(x, p + ".downsample.0", p + ".downsample.1", planes * 4, 1, 1, false);
    engine::TensorId y = conv(x, p + ".conv1", p + ".bn1", planes, 1, 1, true);
    y = conv(y, p + ".conv2", p + ".bn2", planes, 3, 1, true);
    return conv(y, p + ".conv3", p + ".bn3", planes * 4, 1, 1, true, &shortcut);
  }

  std::vector<engine::TensorId> module(std::vector<engine::TensorId> xs, const std::string& p,
                                       const std::vector<uint32_t>& widths) {
    const size_t nb = xs.size();
    for (size_t b = 0; b < nb; ++b)
      for (int k = 0; k < 4; ++k) xs[b] = basic_block(xs[b], p + ".branches." + std::to_string(b) + "." + std::to_string(k));
    std::vector<engine::TensorId> out;
    for (size_t i = 0; i < nb; ++i) {
      const std::string f = p + ".fuse_layers." + std::to_string(i);
      engine::TensorId acc{};
      bool have = false;
      for (size_t j = 0; j < nb; ++j) {
        const bool last = j + 1 == nb;
        if (j == i) {
          if (!have) {
            acc = xs[j];
            have = true;
          } else {
            acc = add(acc, xs[j], last, f + ".identity");
          }
        } else if (j > i) {  // 1x1 conv + BN at the low resolution, then nearest upsampling into the sum
          const std::string q = f + "." + std::to_string(j);
          const engine::TensorId t = conv(xs[j], q + ".0", q + ".1", widths[i], 1, 1, false);
          acc = have ? add(acc, t, last, q) : t;  // j > i never comes first (j = 0 <= i)
          have = true;
        } else {  // (i - j) stride-2 3x3 convs; the last one adds into the running sum
          engine::TensorId t = xs[j];
          for (size_t k = 0; k < i - j; ++k) {
            const std::string q = f + "." + std::to_string(j) + "." + std::to_string(k);
            const bool final_step = k + 1 == i - j;
            if (!final_step) {
              t = conv(t, q + ".0", q + ".1", widths[j], 3, 2, true);
            } else if (have) {
              t = conv(t, q + ".0", q + ".1", widths[i], 3, 2, last, &acc, true);
            } else {
              t = conv(t, q + ".0", q + ".1", widths[i], 3, 2, last);
            }
          }
          acc = t;
          have = true;
        }
      }
      out.push_back(acc);
    }
    return out;
  }
};

}  // namespace

HrnetFeatures build(engine::Graph& g, engine::TensorId images, const HrnetConfig& c, double* flops);

double HrnetConfig::flops() const {
  engine::Graph g;
  double f = 0;
  build(g, g.input("images", {batch, height, width_px, 3}), *this, &f);
  return f;
}

HrnetFeatures add_hrnet(engine::Graph& g, engine::TensorId images, const HrnetConfig& c) {
  return build(g, images, c, nullptr);
}

HrnetFeatures build(engine::Graph& g, engine::TensorId images, const HrnetConfig& c, double* flops) {
  const auto& in = g.desc(images);
  if (in.shape != std::vector<uint32_t>{c.batch, c.height, c.width_px, 3})
    VMP_FAIL("hrnet: images must be [batch, height, width, 3]");
  if (c.height % 32 || c.width_px % 32) VMP_FAIL("hrnet: height and width must be multiples of 32");
  Builder b{g, c.batch};
  b.prefix = c.prefix.empty() ? "" : c.prefix + ".";
  const std::vector<uint32_t> w = {c.width, 2 * c.width, 4 * c.width, 8 * c.width};
  engine::TensorId x = b.conv(images, "conv1", "bn1", 64, 3, 2, true);
  x = b.conv(x, "conv2", "bn2", 64, 3, 2, true);
  for (int k = 0; k < 4; ++k) x = b.bottleneck(x, "layer1." + std::to_string(k), 64);
  std::vector<engine::TensorId> ys = {b.conv(x, "transition1.0.0", "transition1.0.1", w[0], 3, 1, true),
                                      b.conv(x, "transition1.1.0.0", "transition1.1.0.1", w[1], 3, 2, true)};
  for (uint32_t m = 0; m < c.modules[0]; ++m) ys = b.module(ys, "stage2." + std::to_string(m), {w[0], w[1]});
  ys.push_back(b.conv(ys.back(), "transition2.2.0.0", "transition2.2.0.1", w[2], 3, 2, true));
  for (uint32_t m = 0; m < c.modules[1]; ++m) ys = b.module(ys, "stage3." + std::to_string(m), {w[0], w[1], w[2]});
  ys.push_back(b.conv(ys.back(), "transition3.3.0.0", "transition3.3.0.1", w[3], 3, 2, true));
  for (uint32_t m = 0; m < c.modules[2]; ++m) ys = b.module(ys, "stage4." + std::to_string(m), w);
  HrnetFeatures out;
  std::copy(ys.begin(), ys.end(), out.branches.begin());
  if (c.branches_only) {
    if (flops) *flops = b.flops;
    return out;
  }
  // Head: y = incre0(b0); y = incre_{i+1}(b_{i+1}) + downsamp_i(y), the last fused as a residual.
  engine::TensorId y = b.bottleneck(ys[0], "incre_modules.0.0", c.head[0]);
  std::vector<engine::TensorId> feats;
  for (int i = 0; i < 3; ++i) {
    const engine::TensorId t = b.bottleneck(ys[i + 1], "incre_modules." + std::to_string(i + 1) + ".0", c.head[i + 1]);
    const std::string p = "downsamp_modules." + std::to_string(i);
    y = b.conv(y, p + ".0", p + ".1", c.head[i + 1] * 4, 3, 2, true, &t, false, true);
    feats.push_back(y);
  }
  if (flops) *flops = b.flops;
  out.f8 = feats[0], out.f16 = feats[1], out.f32 = feats[2];
  return out;
}

}  // namespace vmp
