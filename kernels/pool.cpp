// SPDX-License-Identifier: MIT
#include "kernels/pool.h"

#include "kernels/launch.h"
#include "kernels/op_adapter.h"
#include "vmp_shaders.h"

namespace kernels {

using engine::BindingKind;

MaxPool2d::MaxPool2d(engine::Device& d)
    : device_(d),
      pipeline_(elementwise_pipeline(d, shaders::maxpool2d, {BindingKind::texel_rgba32f, BindingKind::storage},
                                     sizeof(MaxPool2dPush))) {}

void MaxPool2d::record(engine::Stream& s, const MaxPoolShape& sh, const engine::Binding& x,
                       const engine::Binding& out) const {
  if (!sh.N || !sh.H || !sh.W || !sh.C || !sh.KH || !sh.KW || !sh.stride) VMP_FAIL("maxpool2d: sizes must be positive");
  if (sh.H + sh.pad + sh.pad_end < sh.KH || sh.W + sh.pad + sh.pad_end < sh.KW || sh.pad >= sh.KH || sh.pad >= sh.KW)
    VMP_FAIL("maxpool2d: the window must fit the padded input and every window must touch it");
  const uint32_t cq = round_up4(sh.C) / 4;
  require_floats("maxpool2d", "x", x, uint64_t(sh.N) * sh.H * sh.W * cq * 4);
  require_floats("maxpool2d", "out", out, uint64_t(sh.N) * sh.Ho() * sh.Wo() * cq * 4);
  s.dispatch(pipeline_, {x, out}, MaxPool2dPush{sh.N, sh.H, sh.W, cq, sh.Ho(), sh.Wo(), sh.KH, sh.KW, sh.stride, sh.pad},
             engine::grid_1d(device_, uint64_t(sh.N) * sh.Ho() * sh.Wo() * cq, kLocalSize));
}

// The graph op on this launcher (an engine::OpKernel adapter) and its registration, which
// kernels::register_ops() calls.

namespace {

using namespace adapter;

// maxpool2d (x [N, H, W, C]) -> [N, Ho, Wo, C]; attrs kernel (square window), stride, pad (before),
// pad_end (after; -1: as before).
class MaxPool2dOp : public engine::OpKernel {
 public:
  MaxPool2dOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    expect_arity(n, 1, 1, 1);
    const TensorDesc &x = in_desc(g, n, 0), &y = out_desc(g, n, 0);
    if (x.shape.size() != 4) VMP_FAIL("x must be [N, H, W, C]");
    const double k = n.attrs.number("kernel", 2), stride = n.attrs.number("stride", 2), pad = n.attrs.number("pad", 0),
                 pad_end = n.attrs.number("pad_end", -1);
    if (k < 1 || k > 64 || stride < 1 || pad < 0 || pad >= k || pad_end < -1 || pad_end >= k)
      VMP_FAIL("kernel, stride or padding out of range");
    s_.N = x.shape[0], s_.H = x.shape[1], s_.W = x.shape[2], s_.C = x.shape[3];
    s_.KH = s_.KW = static_cast<uint32_t>(k);
    s_.stride = static_cast<uint32_t>(stride);
    s_.pad = static_cast<uint32_t>(pad);
    s_.pad_end = pad_end < 0 ? s_.pad : static_cast<uint32_t>(pad_end);
    if (s_.H + s_.pad + s_.pad_end < s_.KH || s_.W + s_.pad + s_.pad_end < s_.KW) VMP_FAIL("window larger than the input");
    expect_output_shape(y, {s_.N, s_.Ho(), s_.Wo(), s_.C});
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    op_.record(s, s_, in[0].binding, out[0].binding);
  }
  double bytes() const override {
    return 4.0 * round_up4(s_.C) * s_.N * (double(s_.H) * s_.W + double(s_.Ho()) * s_.Wo());
  }

 private:
  MaxPool2d op_;
  MaxPoolShape s_;
};

}  // namespace

void register_pool_ops(engine::OpRegistry& r) {
  // Each op's attribute keys (numbers, then text): what its constructor reads, nothing else.
  r.add("maxpool2d", factory<MaxPool2dOp>(), {{"kernel", "stride", "pad", "pad_end"}, {}});
}

}  // namespace kernels
