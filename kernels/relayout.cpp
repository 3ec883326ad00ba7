// SPDX-License-Identifier: MIT
#include "kernels/relayout.h"

#include "kernels/gemm.h"
#include "kernels/launch.h"
#include "kernels/op_adapter.h"
#include "vmp_shaders.h"

namespace kernels {

using engine::BindingKind;

DepthToSpace::DepthToSpace(engine::Device& d)
    : device_(d),
      pipeline_(elementwise_pipeline(d, shaders::depth_to_space, {BindingKind::texel_rgba32f, BindingKind::storage},
                                     sizeof(DepthToSpacePush))) {}

void DepthToSpace::record(engine::Stream& s, const engine::Binding& x, const engine::Binding& out, uint32_t N,
                          uint32_t H, uint32_t W, uint32_t C, uint32_t b) const {
  if (!N || !H || !W || !C || !b) VMP_FAIL("depth_to_space: sizes must be positive");
  const uint32_t cqi = round_up4(C * b * b) / 4, cqo = round_up4(C) / 4;
  require_floats("depth_to_space", "x", x, uint64_t(N) * H * W * cqi * 4);
  const uint64_t quads = uint64_t(N) * H * b * W * b * cqo;
  require_floats("depth_to_space", "out", out, quads * 4);
  s.dispatch(pipeline_, {x, out}, DepthToSpacePush{N, H, W, C, b, cqi, cqo}, engine::grid_1d(device_, quads, kLocalSize));
}

Reshape::Reshape(engine::Device& d)
    : device_(d),
      pipeline_(elementwise_pipeline(d, shaders::reshape, {BindingKind::texel_rgba32f, BindingKind::storage},
                                     sizeof(ReshapePush))) {}

void Reshape::record(engine::Stream& s, const engine::Binding& x, const engine::Binding& out, uint64_t elements,
                     uint32_t cin, uint32_t cout) const {
  if (!elements || !cin || !cout || elements % cin || elements % cout) VMP_FAIL("reshape: sizes do not fit together");
  const uint64_t rows_out = elements / cout;
  if (rows_out > UINT32_MAX) VMP_FAIL("reshape: too many rows");
  require_floats("reshape", "x", x, elements / cin * round_up4(cin));
  require_floats("reshape", "out", out, rows_out * round_up4(cout));
  s.dispatch(pipeline_, {x, out}, ReshapePush{uint32_t(rows_out), cin, cout, round_up4(cin) / 4, round_up4(cout) / 4},
             engine::grid_1d(device_, rows_out * (round_up4(cout) / 4), kLocalSize));
}

// The graph ops on these launchers (engine::OpKernel adapters) and their registration, which
// kernels::register_ops() calls.

namespace {

using namespace adapter;

// depth_to_space (x [N, H, W, C*b*b]) -> [N, H*b, W*b, C]; attr block (b).
class DepthToSpaceOp : public engine::OpKernel {
 public:
  DepthToSpaceOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    expect_arity(n, 1, 1, 1);
    const TensorDesc &x = in_desc(g, n, 0), &y = out_desc(g, n, 0);
    const double b = n.attrs.number("block", 2);
    if (b < 1 || b > 64 || b != double(uint32_t(b))) VMP_FAIL("block out of range");
    b_ = uint32_t(b);
    if (x.shape.size() != 4 || x.shape[3] % (b_ * b_)) VMP_FAIL("x must be [N, H, W, C*b*b]");
    N_ = x.shape[0], H_ = x.shape[1], W_ = x.shape[2], C_ = x.shape[3] / (b_ * b_);
    expect_output_shape(y, {N_, H_ * b_, W_ * b_, C_});
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    op_.record(s, in[0].binding, out[0].binding, N_, H_, W_, C_, b_);
  }
  double bytes() const override { return 8.0 * N_ * H_ * W_ * round_up4(C_ * b_ * b_); }

 private:
  DepthToSpace op_;
  uint32_t N_, H_, W_, C_, b_;
};

// reshape (x) -> out of the same element count in another shape (dense row-major order kept).
class ReshapeOp : public engine::OpKernel {
 public:
  ReshapeOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    expect_arity(n, 1, 1, 1);
    const TensorDesc &x = in_desc(g, n, 0), &y = out_desc(g, n, 0);
    if (x.elements() != y.elements()) VMP_FAIL("x and out must hold the same number of elements");
    elements_ = x.elements(), cin_ = x.last(), cout_ = y.last();
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    op_.record(s, in[0].binding, out[0].binding, elements_, cin_, cout_);
  }
  double bytes() const override { return 8.0 * double(elements_); }

 private:
  Reshape op_;
  uint64_t elements_;
  uint32_t cin_, cout_;
};

}  // namespace

void register_relayout_ops(engine::OpRegistry& r) {
  // Each op's attribute keys (numbers, then text): what its constructor reads, nothing else.
  r.add("depth_to_space", factory<DepthToSpaceOp>(), {{"block"}, {}});
  r.add("reshape", factory<ReshapeOp>());
}

}  // namespace kernels
