// SPDX-License-Identifier: MIT
#include "kernels/pad.h"

#include "kernels/gemm.h"
#include "kernels/launch.h"
#include "kernels/op_adapter.h"
#include "vmp_shaders.h"

namespace kernels {

using engine::BindingKind;

Pad::Pad(engine::Device& d)
    : device_(d),
      pipeline_(elementwise_pipeline(d, shaders::pad, {BindingKind::texel_rgba32f, BindingKind::storage}, sizeof(PadPush))) {}

void Pad::record(engine::Stream& s, const PadShape& sh, const engine::Binding& x, const engine::Binding& out) const {
  if (!sh.N || !sh.H || !sh.W || !sh.C) VMP_FAIL("pad: sizes must be positive");
  const uint32_t cqi = round_up4(sh.C) / 4, cqo = round_up4(sh.Co()) / 4;
  require_floats("pad", "x", x, uint64_t(sh.N) * sh.H * sh.W * cqi * 4);
  require_floats("pad", "out", out, uint64_t(sh.N) * sh.Ho() * sh.Wo() * cqo * 4);
  s.dispatch(pipeline_, {x, out},
             PadPush{sh.N, sh.H, sh.W, sh.C, cqi, sh.Ho(), sh.Wo(), sh.Co(), cqo, sh.top, sh.left, sh.front},
             engine::grid_1d(device_, uint64_t(sh.N) * sh.Ho() * sh.Wo() * cqo, kLocalSize));
}

// The graph op on this launcher (an engine::OpKernel adapter) and its registration, which
// kernels::register_ops() calls.

namespace {

using namespace adapter;

// pad (x [N, H, W, C]) -> [N, H + top + bottom, W + left + right, C + front + back], zeros added;
// attrs top, bottom, left, right, front, back.
class PadOp : public engine::OpKernel {
 public:
  PadOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    expect_arity(n, 1, 1, 1);
    const TensorDesc &x = in_desc(g, n, 0), &y = out_desc(g, n, 0);
    if (x.shape.size() != 4) VMP_FAIL("x must be [N, H, W, C]");
    auto amount = [&](const char* key) {
      const double v = n.attrs.number(key, 0);
      if (v < 0 || v > 65536 || v != double(uint32_t(v))) VMP_FAIL(std::string("pad amount '") + key + "' out of range");
      return static_cast<uint32_t>(v);
    };
    s_ = {x.shape[0], x.shape[1], x.shape[2], x.shape[3], amount("top"), amount("bottom"), amount("left"),
          amount("right"), amount("front"), amount("back")};
    expect_output_shape(y, {s_.N, s_.Ho(), s_.Wo(), s_.Co()});
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    op_.record(s, s_, in[0].binding, out[0].binding);
  }
  double bytes() const override {
    return 4.0 * s_.N * (double(s_.H) * s_.W * round_up4(s_.C) + double(s_.Ho()) * s_.Wo() * round_up4(s_.Co()));
  }

 private:
  Pad op_;
  PadShape s_;
};

}  // namespace

void register_pad_ops(engine::OpRegistry& r) {
  // Each op's attribute keys (numbers, then text): what its constructor reads, nothing else.
  r.add("pad", factory<PadOp>(), {{"top", "bottom", "left", "right", "front", "back"}, {}});
}

}  // namespace kernels
