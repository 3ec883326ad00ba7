// SPDX-License-Identifier: MIT
#include "kernels/activation.h"

#include "kernels/launch.h"
#include "kernels/op_adapter.h"
#include "vmp_shaders.h"

namespace kernels {

using engine::BindingKind;

ActivationOp::ActivationOp(engine::Device& device) : device_(device) {}

void ActivationOp::record(engine::Stream& s, const engine::Binding& x, const engine::Binding& out, uint32_t n,
                          const Epilogue& act) const {
  require_floats("activation", "x", x, n);
  require_floats("activation", "out", out, n);
  // One pipeline per activation (common.glsl, vmp_act): lavapipe would run every activation's branch.
  const auto& pipeline = elementwise_pipeline(device_, shaders::activation, {BindingKind::texel_rgba32f, BindingKind::storage},
                                              sizeof(ActivationPush), epilogue_spec(static_cast<uint32_t>(act.act), 0));
  s.dispatch(pipeline, {x, out}, ActivationPush{n, static_cast<uint32_t>(act.act), act.slope, act.gain},
             engine::grid_1d(device_, n, kLocalSize * 4));
}

// The graph ops on these launchers: engine::OpKernel adapters, each with what it computes, and
// their registration, which kernels::register_ops() calls.

namespace {

using namespace adapter;

// activation (x) -> out: act(x) elementwise; attrs act (gelu | relu | leaky), slope, gain. May run in place.
class ActivationGraphOp : public engine::OpKernel {
 public:
  ActivationGraphOp(engine::Device& d, const Graph& g, const Node& n) : op_(d), e_(epilogue_of(n)) {
    expect_arity(n, 1, 1, 1);
    expect_same(in_desc(g, n, 0), out_desc(g, n, 0));
    n_ = storage_floats(in_desc(g, n, 0));
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    op_.record(s, in[0].binding, out[0].binding, n_, e_);
  }
  double bytes() const override { return ActivationOp::bytes(n_); }
  int in_place_input() const override { return 0; }

 private:
  ActivationOp op_;
  Epilogue e_;
  uint32_t n_;
};

}  // namespace

void register_activation_ops(engine::OpRegistry& r) {
  // Each op's attribute keys (numbers, then text): what its constructor reads, nothing else.
  r.add("activation", factory<ActivationGraphOp>(), {{"slope", "gain"}, {"act"}});
}

}  // namespace kernels
