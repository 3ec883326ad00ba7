// SPDX-License-Identifier: MIT
#include "kernels/copy.h"

#include "engine/error.h"
#include "kernels/op_adapter.h"
#include "vmp_shaders.h"

namespace kernels {

using engine::BindingKind;

Copy::Copy(engine::Device& device)
    : device_(device),
      pipeline_(device.pipeline(engine::PipelineDesc{&shaders::copy,
                                                     {BindingKind::texel_rgba32f, BindingKind::storage},
                                                     sizeof(Push),
                                                     {kLocalSize, 1, 1},
                                                     {}})) {}

void Copy::record(engine::Stream& s, const engine::Binding& src, const engine::Binding& dst, uint32_t n) const {
  const uint64_t bytes = uint64_t(n) * 4;
  if (src.range < bytes || dst.range < bytes)
    VMP_FAIL("copy: a binding is smaller than n = " + std::to_string(n) + " floats");
  s.dispatch(pipeline_, {src, dst}, Push{n}, engine::grid_1d(device_, n, kLocalSize * kPerInvocation));
}

// The graph ops on these launchers: engine::OpKernel adapters, each with what it computes, and
// their registration, which kernels::register_ops() calls.

namespace {

using namespace adapter;

// copy (x) -> out, same shape.
class CopyOp : public engine::OpKernel {
 public:
  CopyOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    expect_arity(n, 1, 1, 1);
    expect_same(in_desc(g, n, 0), out_desc(g, n, 0));
    n_ = storage_floats(in_desc(g, n, 0));
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    op_.record(s, in[0].binding, out[0].binding, n_);
  }
  double bytes() const override { return Copy::bytes(n_); }

 private:
  Copy op_;
  uint32_t n_;
};

}  // namespace

void register_copy_ops(engine::OpRegistry& r) {
  // Each op's attribute keys (numbers, then text): what its constructor reads, nothing else.
  r.add("copy", factory<CopyOp>());
}

}  // namespace kernels
