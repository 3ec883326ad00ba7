// SPDX-License-Identifier: MIT
#include "kernels/conv2d.h"

#include <cmath>
#include <string>

#include "engine/error.h"
#include "kernels/launch.h"
#include "kernels/op_adapter.h"
#include "kernels/winograd.h"
#include "vmp_shaders.h"

namespace kernels {

using engine::BindingKind;

std::vector<float> pack_conv_weight(const float* w, const Conv2dShape& s) {
  const uint32_t cp = round_up4(s.Cin), ld = round_up4(s.Cout);
  std::vector<float> b(size_t(s.KH) * s.KW * cp * ld, 0.f);
  for (uint32_t co = 0; co < s.Cout; ++co)
    for (uint32_t ci = 0; ci < s.Cin; ++ci)
      for (uint32_t ky = 0; ky < s.KH; ++ky)
        for (uint32_t kx = 0; kx < s.KW; ++kx) {
          const size_t k = (size_t(ky) * s.KW + kx) * cp + ci;
          b[k * ld + co] = w[((size_t(co) * s.Cin + ci) * s.KH + ky) * s.KW + kx];
        }
  return b;
}

void fold_batchnorm(std::vector<float>& weight, std::vector<float>& bias, const BatchNorm& bn, uint32_t cout) {
  if (bn.gamma.size() != cout || bn.beta.size() != cout || bn.mean.size() != cout || bn.var.size() != cout)
    VMP_FAIL("fold_batchnorm: batch-norm parameters must hold one value per output channel");
  if (weight.size() % cout) VMP_FAIL("fold_batchnorm: weight size is not a multiple of the output channels");
  if (bias.empty()) bias.assign(cout, 0.f);
  const size_t per = weight.size() / cout;
  for (uint32_t co = 0; co < cout; ++co) {
    const double scale = double(bn.gamma[co]) / std::sqrt(double(bn.var[co]) + double(bn.eps));
    for (size_t i = 0; i < per; ++i) weight[co * per + i] = static_cast<float>(weight[co * per + i] * scale);
    bias[co] = static_cast<float>((double(bias[co]) - bn.mean[co]) * scale + bn.beta[co]);
  }
}

Conv2d::Conv2d(engine::Device& device, Variant variant) : device_(device), variant_(variant) {
  if (variant_ == Variant::subgroup_full_width) variant_ = Variant::subgroup, narrow_ = false, short_ = false;
  if (variant_ == Variant::automatic) variant_ = subgroup_core_fits(device.caps()) ? Variant::subgroup : Variant::simple;
  if (variant_ == Variant::subgroup) {
    if (!subgroup_core_fits(device.caps())) VMP_FAIL("conv2d: the subgroup variant needs shuffles and subgroups of 8, 16 or 32");
    sgs_ = device.caps().subgroup_size;
  }
}

void Conv2d::record(engine::Stream& s, const Conv2dShape& sh, const engine::Binding& x, const engine::Binding& w,
                    const engine::Binding* bias, const engine::Binding* residual, const engine::Binding& out,
                    const Epilogue& ep) const {
  if (!sh.N || !sh.H || !sh.W || !sh.Cin || !sh.Cout || !sh.KH || !sh.KW || !sh.stride)
    VMP_FAIL("conv2d: every dimension must be positive");
  if (sh.H + sh.pad + sh.end() < sh.KH || sh.W + sh.pad + sh.end() < sh.KW)
    VMP_FAIL("conv2d: kernel larger than the padded input");
  const uint32_t cp = round_up4(sh.Cin), ldo = round_up4(sh.Cout);
  const uint64_t M = uint64_t(sh.N) * sh.Ho() * sh.Wo();
  require_floats("conv2d", "x", x, uint64_t(sh.N) * sh.H * sh.W * cp);
  require_floats("conv2d", "weight", w, uint64_t(sh.KH) * sh.KW * cp * ldo);
  require_floats("conv2d", "out", out, M * ldo);  // whole rows: the last quad's padding is written as zero
  if (bias) require_floats("conv2d", "bias", *bias, sh.Cout);
  if (residual) require_floats("conv2d", "residual", *residual, (M - 1) * ldo + sh.Cout);
  Conv2dPush p{sh.N, sh.H, sh.W, cp, sh.Cin, sh.Ho(), sh.Wo(), sh.Cout, ldo, sh.KH, sh.KW, sh.stride, sh.pad,
               0, static_cast<uint32_t>(ep.act), (bias ? 1u : 0u) | (residual ? 2u : 0u) | (ep.act_after_residual ? 4u : 0u), ep.slope, ep.gain};
  engine::PipelineDesc desc;
  desc.bindings = {BindingKind::texel_rgba32f, BindingKind::texel_rgba32f, BindingKind::texel_rgba32f,
                   BindingKind::texel_rgba32f, BindingKind::storage};
  desc.push_bytes = sizeof(Conv2dPush);
  desc.local_size = {kLocalSize, 1, 1};
  desc.spec = epilogue_spec(p.act, p.flags);
  engine::Groups g;
  if (variant_ == Variant::subgroup) {
    const bool ragged = sh.Cin % 4 != 0;
    const bool narrow = narrow_ && sh.Cout <= 2 * sgs_;
    // A short tile where the whole layer has no more output pixels than a subgroup's tile holds
    // (twice its rows when narrow; every short one is built below the GEMM's TM): a lane
    // multiply-adds TM rows a k-quad, used or not.
    uint32_t rows = 0;
    if (short_ && !ragged)
      for (uint32_t r : tiles::kConvShortRows)
        if (!rows && r < subgroup_rows(sgs_) && M <= uint64_t(narrow ? 2 : 1) * r) rows = r;
    // The variants kernels/CMakeLists.txt declares: by subgroup size, narrow output, ragged input
    // channels, short tiles.
    const std::string name = "conv2d_sg" + std::to_string(sgs_) + (narrow ? "_narrow" : "") +
                             (ragged ? "_ragged" : "") + (rows ? "_rows" + std::to_string(rows) : "");
    desc.spirv = shaders::find(name);
    if (!desc.spirv) VMP_FAIL("conv2d: no shader variant " + name + " is built (kernels/CMakeLists.txt)");
    // A short tile: one subgroup a workgroup does the work (the others find no pixels), so that lavapipe
    // spreads the column tiles over its threads rather than running them in one workgroup.
    SubgroupTiling t = rows ? SubgroupTiling{1, kLocalSize / sgs_, (sh.Cout + 4 * sgs_ - 1) / (4 * sgs_), 1}
                            : subgroup_tiling(sgs_, M, sh.Cout);
    if (narrow) {  // one half-subgroup spans every channel; a subgroup takes twice the pixels
      const uint64_t tile_rows = uint64_t(kLocalSize / sgs_) * 2 * (rows ? rows : subgroup_rows(sgs_));
      t = {1, kLocalSize / sgs_, 1, (M + tile_rows - 1) / tile_rows};
    }
    p.wn = t.wn;
    if (t.groups_y > device_.caps().max_group_count[1]) VMP_FAIL("conv2d: too many output pixels for one dispatch");
    g = {t.groups_x, static_cast<uint32_t>(t.groups_y), 1};
  } else {
    desc.spirv = &shaders::conv2d_simple;
    if (M > device_.caps().max_group_count[1]) VMP_FAIL("conv2d: too many output pixels for one dispatch");
    g = {(ldo + kLocalSize - 1) / kLocalSize, static_cast<uint32_t>(M), 1};
  }
  s.dispatch(device_.pipeline(desc), {x, w, bias ? *bias : x, residual ? *residual : x, out}, p, g);
}

// The graph ops on these launchers: engine::OpKernel adapters, each with what it computes, and
// their registration, which kernels::register_ops() calls.

namespace {

using namespace adapter;

// conv2d (x [N, H, W, Cin], weight [Cout, Cin, KH, KW] [, bias [Cout]] [, bn gamma, beta, mean, var]
// [, residual [N, Ho, Wo, Cout]]) -> [N, Ho, Wo, Cout]; attrs stride, pad (before), pad_end (after; -1:
// as before), act, act_after_residual,
// bias, bn, eps, residual. Batch-norm is folded and the weight packed once, at compile time. 3x3
// stride-1 layers that Winograd runs faster (kernels::winograd_preferred) go through it instead.
class Conv2dOp : public engine::OpKernel {
 public:
  Conv2dOp(engine::Device& d, const Graph& g, const Node& n) : conv_(d), e_(epilogue_of(n)) {
    has_bias_ = n.attrs.number("bias", 0) != 0;
    has_bn_ = n.attrs.number("bn", 0) != 0;
    has_res_ = n.attrs.number("residual", 0) != 0;
    const size_t want = 2 + (has_bias_ ? 1 : 0) + (has_bn_ ? 4 : 0) + (has_res_ ? 1 : 0);
    expect_arity(n, want, want, 1);
    const TensorDesc& y = out_desc(g, n, 0);
    s_ = conv2d_node_shape(g, n);
    if (y.shape != std::vector<uint32_t>{s_.N, s_.Ho(), s_.Wo(), s_.Cout})
      VMP_FAIL("output '" + y.name + "' must be [" + std::to_string(s_.N) + ", " + std::to_string(s_.Ho()) + ", " +
               std::to_string(s_.Wo()) + ", " + std::to_string(s_.Cout) + "]");
    if (has_res_) expect_same(in_desc(g, n, want - 1), y);
    e_.act_after_residual = n.attrs.number("act_after_residual", 0) != 0;
    eps_ = static_cast<float>(n.attrs.number("eps", 1e-5));
    if (winograd_preferred(d.caps(), s_)) winograd_ = std::make_unique<WinogradConv3x3>(d);
  }
  uint64_t scratch_bytes() const override { return winograd_ ? WinogradConv3x3::scratch_bytes(s_) : 0; }
  void set_scratch(const engine::Binding& b) override { scratch_ = b; }
  bool owns_weights() const override { return true; }
  void load_weights(engine::Device& d, const std::function<std::vector<float>(size_t)>& fetch) override {
    std::vector<float> w = fetch(1), b;
    size_t next = 2;
    if (has_bias_) b = fetch(next++);
    if (has_bn_) {
      BatchNorm bn;
      bn.gamma = fetch(next);
      bn.beta = fetch(next + 1);
      bn.mean = fetch(next + 2);
      bn.var = fetch(next + 3);
      bn.eps = eps_;
      fold_batchnorm(w, b, bn, s_.Cout);
    }
    const std::vector<float> packed = winograd_ ? pack_winograd_weight(w.data(), s_) : pack_conv_weight(w.data(), s_);
    weight_ = std::make_unique<engine::Buffer>(d, packed.size() * 4, engine::MemoryKind::device, "conv weight");
    d.upload(*weight_, 0, packed.data(), packed.size() * 4);
    if (!b.empty()) {
      b.resize(round_up4(s_.Cout), 0.f);
      bias_ = std::make_unique<engine::Buffer>(d, b.size() * 4, engine::MemoryKind::device, "conv bias");
      d.upload(*bias_, 0, b.data(), b.size() * 4);
    }
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    const engine::Binding bias = bias_ ? bias_->all() : engine::Binding{};
    if (winograd_) {
      winograd_->record(s, s_, in[0].binding, weight_->all(), bias_ ? &bias : nullptr,
                        has_res_ ? &in.back().binding : nullptr, out[0].binding, scratch_, e_);
      return;
    }
    conv_.record(s, s_, in[0].binding, weight_->all(), bias_ ? &bias : nullptr, has_res_ ? &in.back().binding : nullptr,
                 out[0].binding, e_);
  }
  double flops() const override { return s_.flops(); }
  // The input, output, weights (and residual) once each: what a memory-bound layer must move.
  double bytes() const override {
    const double in = double(s_.N) * s_.H * s_.W * round_up4(s_.Cin), out = double(s_.N) * s_.Ho() * s_.Wo() * round_up4(s_.Cout);
    return 4.0 * (in + out * (has_res_ ? 2 : 1) + double(s_.KH) * s_.KW * round_up4(s_.Cin) * round_up4(s_.Cout));
  }

 private:
  Conv2d conv_;
  Epilogue e_;
  Conv2dShape s_;
  float eps_ = 1e-5f;
  bool has_bias_ = false, has_bn_ = false, has_res_ = false;
  std::unique_ptr<engine::Buffer> weight_, bias_;
  std::unique_ptr<WinogradConv3x3> winograd_;
  engine::Binding scratch_;
};

}  // namespace

Conv2dShape conv2d_node_shape(const engine::Graph& g, const engine::Node& n) {
  if (n.inputs.size() < 2) VMP_FAIL("conv2d takes x and a weight");
  const engine::TensorDesc &x = adapter::in_desc(g, n, 0), &w = adapter::in_desc(g, n, 1);
  if (x.shape.size() != 4 || w.shape.size() != 4) VMP_FAIL("x must be [N, H, W, C] and the weight [Cout, Cin, KH, KW]");
  Conv2dShape s;
  s.N = x.shape[0];
  s.H = x.shape[1];
  s.W = x.shape[2];
  s.Cin = x.shape[3];
  s.Cout = w.shape[0];
  s.KH = w.shape[2];
  s.KW = w.shape[3];
  s.stride = static_cast<uint32_t>(n.attrs.number("stride", 1));
  s.pad = static_cast<uint32_t>(n.attrs.number("pad", s.KH / 2));
  s.pad_end = static_cast<int32_t>(n.attrs.number("pad_end", -1));
  if (w.shape[1] != s.Cin)
    VMP_FAIL("weight takes " + std::to_string(w.shape[1]) + " input channels, x has " + std::to_string(s.Cin));
  if (s.stride == 0 || s.pad_end < -1 || s.H + s.pad + s.end() < s.KH || s.W + s.pad + s.end() < s.KW)
    VMP_FAIL("kernel, stride or padding out of range");
  return s;
}

void register_conv2d_ops(engine::OpRegistry& r) {
  // Each op's attribute keys (numbers, then text): what its constructor reads, nothing else.
  r.add("conv2d", factory<Conv2dOp>(),
        {{"slope", "gain", "act_after_residual", "bias", "bn", "eps", "residual", "stride", "pad", "pad_end"},
         {"act"}});
}

}  // namespace kernels
