// SPDX-License-Identifier: MIT
#include "kernels/softmax.h"

#include "engine/error.h"
#include "kernels/launch.h"
#include "kernels/op_adapter.h"
#include "vmp_shaders.h"

namespace kernels {

using engine::BindingKind;
constexpr uint32_t kLocal = 64;

Softmax::Softmax(engine::Device& device) : device_(device) {}

void Softmax::record(engine::Stream& s, const engine::Binding& x, const engine::Binding& out, uint32_t rows,
                     uint32_t L, uint32_t ld, float scale, const engine::Binding* mask, uint32_t rows_per_batch,
                     uint32_t ldm) const {
  if (rows == 0 || L == 0) VMP_FAIL("softmax: rows and L must be positive");
  if (ld % 4 || ld < L) VMP_FAIL("softmax: row stride must be a multiple of 4 and at least L");
  if (mask && (ldm % 4 || ldm < L || rows_per_batch == 0))
    VMP_FAIL("softmax: mask row stride must be a multiple of 4 and at least L, rows_per_batch positive");
  if (x.range < uint64_t(rows) * ld * 4 || out.range < uint64_t(rows) * ld * 4)
    VMP_FAIL("softmax: x or out holds fewer than rows * ld floats");
  const uint32_t batches = mask ? (rows + rows_per_batch - 1) / rows_per_batch : 0;
  if (mask && mask->range < uint64_t(batches) * ldm * 4) VMP_FAIL("softmax: mask holds fewer than batches * ldm floats");
  SoftmaxPush p{rows, L, ld, rows_per_batch ? rows_per_batch : 1, mask ? ldm : 0, mask ? 1u : 0u, scale};
  // With or without the mask, fixed per pipeline (common.glsl, vmp_flags).
  const auto& pipeline = device_.pipeline(engine::PipelineDesc{
      &shaders::softmax, {BindingKind::texel_rgba32f, BindingKind::texel_rgba32f, BindingKind::storage},
      sizeof(SoftmaxPush), {kLocal, 1, 1}, epilogue_spec(0, p.has_mask)});
  s.dispatch(pipeline, {x, mask ? *mask : x, out}, p, engine::grid_1d(device_, rows, kLocal));
}

// The graph ops on these launchers: engine::OpKernel adapters, each with what it computes, and
// their registration, which kernels::register_ops() calls.

namespace {

using namespace adapter;

// softmax (x [.., L]) -> out: softmax over the last axis of scale * x; attr scale. May run in place.
class SoftmaxOp : public engine::OpKernel {
 public:
  SoftmaxOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    expect_arity(n, 1, 1, 1);
    const TensorDesc& x = in_desc(g, n, 0);
    expect_same(x, out_desc(g, n, 0));
    rows_ = static_cast<uint32_t>(x.rows());
    L_ = x.last();
    ld_ = x.row_stride();
    scale_ = static_cast<float>(n.attrs.number("scale", 1.0));
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    op_.record(s, in[0].binding, out[0].binding, rows_, L_, ld_, scale_);
  }
  double bytes() const override { return Softmax::bytes(rows_, ld_); }
  int in_place_input() const override { return 0; }

 private:
  Softmax op_;
  uint32_t rows_ = 0, L_ = 0, ld_ = 0;
  float scale_ = 1.f;
};

}  // namespace

void register_softmax_ops(engine::OpRegistry& r) {
  // Each op's attribute keys (numbers, then text): what its constructor reads, nothing else.
  r.add("softmax", factory<SoftmaxOp>(), {{"scale"}, {}});
}

}  // namespace kernels
