// SPDX-License-Identifier: MIT
#include "kernels/depthwise.h"

#include "kernels/launch.h"
#include "kernels/op_adapter.h"
#include "vmp_shaders.h"

namespace kernels {

using engine::BindingKind;
constexpr BindingKind kTex = BindingKind::texel_rgba32f;

DepthwiseConv2d::DepthwiseConv2d(engine::Device& d) : device_(d) {}

const engine::Pipeline& DepthwiseConv2d::pipeline_for(const DepthwiseShape& s, const DepthwiseConv2dPush& p) const {
  const engine::SpirvBlob* blob = &shaders::depthwise_conv2d;
  if (unrolled(s)) {
    const std::string name = "depthwise_conv2d_k" + std::to_string(s.KH) + "_s" + std::to_string(s.stride);
    blob = shaders::find(name);
    if (!blob) VMP_FAIL("depthwise_conv2d: no shader variant " + name + " is built (kernels/CMakeLists.txt)");
  }
  return elementwise_pipeline(device_, *blob, {kTex, kTex, kTex, BindingKind::storage}, sizeof(DepthwiseConv2dPush),
                              epilogue_spec(p.act, p.flags));
}

double DepthwiseConv2d::bytes(const DepthwiseShape& s) {
  const double cp = round_up4(s.C);
  return 4.0 * cp * (double(s.N) * s.H * s.W + double(s.N) * s.Ho() * s.Wo() + double(s.KH) * s.KW + 1);
}

void DepthwiseConv2d::record(engine::Stream& s, const DepthwiseShape& sh, const engine::Binding& x,
                             const engine::Binding& w, const engine::Binding* bias, const engine::Binding& out,
                             Activation act) const {
  if (!sh.N || !sh.H || !sh.W || !sh.C || !sh.KH || !sh.KW || !sh.stride)
    VMP_FAIL("depthwise_conv2d: every dimension must be positive");
  if (sh.KH > kMaxKernel || sh.KW > kMaxKernel)
    VMP_FAIL("depthwise_conv2d: kernels up to " + std::to_string(kMaxKernel) + "x" + std::to_string(kMaxKernel));
  if (sh.H + sh.pad_y + sh.pad_bottom < sh.KH || sh.W + sh.pad_x + sh.pad_right < sh.KW)
    VMP_FAIL("depthwise_conv2d: kernel larger than the padded input");
  const uint32_t cq = round_up4(sh.C) / 4, Ho = sh.Ho(), Wo = sh.Wo();
  require_floats("depthwise_conv2d", "x", x, uint64_t(sh.N) * sh.H * sh.W * cq * 4);
  require_floats("depthwise_conv2d", "weight", w, uint64_t(sh.KH) * sh.KW * cq * 4);
  require_floats("depthwise_conv2d", "out", out, uint64_t(sh.N) * Ho * Wo * cq * 4);
  if (bias) require_floats("depthwise_conv2d", "bias", *bias, uint64_t(cq) * 4);
  const DepthwiseConv2dPush p{sh.N, sh.H, sh.W, cq, sh.C, Ho, Wo, sh.KH, sh.KW, sh.stride,
                              sh.pad_y, sh.pad_x, static_cast<uint32_t>(act), bias ? 1u : 0u};
  const uint32_t rows = unrolled(sh) ? kBlockRows : 1, pix = unrolled(sh) ? kBlockPixels : kPixelsPerInvocation;
  const uint64_t runs = uint64_t(sh.N) * ((Ho + rows - 1) / rows) * ((Wo + pix - 1) / pix) * cq;
  s.dispatch(pipeline_for(sh, p), {x, w, bias ? *bias : w, out}, p, engine::grid_1d(device_, runs, kLocalSize));
}

// The graph op on this launcher (an engine::OpKernel adapter) and its registration, which
// kernels::register_ops() calls.

namespace {

using namespace adapter;

// depthwise_conv2d (x [N, H, W, C], weight [KH, KW, C] [, bias [C]]) -> [N, Ho, Wo, C]; attrs
// stride, pad (before: top and left), pad_end (after: bottom and right; -1: as before), act, bias.
class DepthwiseConv2dOp : public engine::OpKernel {
 public:
  DepthwiseConv2dOp(engine::Device& d, const Graph& g, const Node& n) : op_(d), act_(epilogue_of(n).act) {
    has_bias_ = n.attrs.number("bias", 0) != 0;
    expect_arity(n, has_bias_ ? 3 : 2, has_bias_ ? 3 : 2, 1);
    const TensorDesc &x = in_desc(g, n, 0), &w = in_desc(g, n, 1), &y = out_desc(g, n, 0);
    if (x.shape.size() != 4 || w.shape.size() != 3) VMP_FAIL("x must be [N, H, W, C] and the weight [KH, KW, C]");
    if (w.shape[2] != x.shape[3])
      VMP_FAIL("weight has " + std::to_string(w.shape[2]) + " channels, x has " + std::to_string(x.shape[3]));
    s_.N = x.shape[0], s_.H = x.shape[1], s_.W = x.shape[2], s_.C = x.shape[3];
    s_.KH = w.shape[0], s_.KW = w.shape[1];
    const double stride = n.attrs.number("stride", 1), pad = n.attrs.number("pad", s_.KH / 2),
                 pad_end = n.attrs.number("pad_end", -1);
    if (stride < 1 || pad < 0 || pad_end < -1 || pad > 64 || pad_end > 64) VMP_FAIL("stride or padding out of range");
    s_.stride = static_cast<uint32_t>(stride);
    s_.pad_y = s_.pad_x = static_cast<uint32_t>(pad);
    s_.pad_bottom = s_.pad_right = pad_end < 0 ? s_.pad_y : static_cast<uint32_t>(pad_end);
    if (s_.KH > DepthwiseConv2d::kMaxKernel || s_.KW > DepthwiseConv2d::kMaxKernel) VMP_FAIL("kernels up to 5x5");
    if (s_.H + s_.pad_y + s_.pad_bottom < s_.KH || s_.W + s_.pad_x + s_.pad_right < s_.KW)
      VMP_FAIL("kernel larger than the padded input");
    if (has_bias_ && in_desc(g, n, 2).shape != std::vector<uint32_t>{s_.C}) VMP_FAIL("bias must be [C]");
    expect_output_shape(y, {s_.N, s_.Ho(), s_.Wo(), s_.C});
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    op_.record(s, s_, in[0].binding, in[1].binding, has_bias_ ? &in[2].binding : nullptr, out[0].binding, act_);
  }
  double flops() const override { return s_.flops(); }
  double bytes() const override { return DepthwiseConv2d::bytes(s_); }

 private:
  DepthwiseConv2d op_;
  Activation act_;
  DepthwiseShape s_;
  bool has_bias_ = false;
};

}  // namespace

void register_depthwise_ops(engine::OpRegistry& r) {
  // Each op's attribute keys (numbers, then text): what its constructor reads, nothing else.
  r.add("depthwise_conv2d", factory<DepthwiseConv2dOp>(), {{"stride", "pad", "pad_end", "bias"}, {"act"}});
}

}  // namespace kernels
