// SPDX-License-Identifier: MIT
#include "kernels/scaled_add.h"

#include "engine/error.h"
#include "kernels/launch.h"
#include "kernels/op_adapter.h"
#include "vmp_shaders.h"

namespace kernels {

using engine::BindingKind;

ScaledAdd::ScaledAdd(engine::Device& device) : device_(device) {}

void ScaledAdd::record(engine::Stream& s, const engine::Binding& x, const engine::Binding& y,
                       const engine::Binding& out, uint32_t n, float alpha, float beta, Activation act) const {
  const uint64_t bytes = uint64_t(n) * 4;
  if (x.range < bytes || y.range < bytes || out.range < bytes)
    VMP_FAIL("scaled_add: a binding is smaller than n = " + std::to_string(n) + " floats");
  // One pipeline per activation (common.glsl, vmp_act): lavapipe would run every activation's branch.
  const auto& pipeline = elementwise_pipeline(
      device_, shaders::scaled_add, {BindingKind::texel_rgba32f, BindingKind::texel_rgba32f, BindingKind::storage},
      sizeof(Push), epilogue_spec(static_cast<uint32_t>(act), 0));
  s.dispatch(pipeline, {x, y, out}, Push{n, alpha, beta, static_cast<uint32_t>(act)}, engine::grid_1d(device_, n, kLocalSize * kPerInvocation));
}

// The graph ops on these launchers: engine::OpKernel adapters, each with what it computes, and
// their registration, which kernels::register_ops() calls.

namespace {

using namespace adapter;

// scaled_add (x, y) -> out = act(alpha x + beta y), all of one shape; attrs alpha, beta, act (none,
// relu, relu6, ...). May run in place.
class ScaledAddOp : public engine::OpKernel {
 public:
  ScaledAddOp(engine::Device& d, const Graph& g, const Node& n) : op_(d), act_(epilogue_of(n).act) {
    expect_arity(n, 2, 2, 1);
    expect_same(in_desc(g, n, 0), in_desc(g, n, 1));
    expect_same(in_desc(g, n, 0), out_desc(g, n, 0));
    n_ = storage_floats(in_desc(g, n, 0));
    alpha_ = static_cast<float>(n.attrs.number("alpha", 1));
    beta_ = static_cast<float>(n.attrs.number("beta", 1));
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    op_.record(s, in[0].binding, in[1].binding, out[0].binding, n_, alpha_, beta_, act_);
  }
  double flops() const override { return ScaledAdd::flops(n_); }
  double bytes() const override { return ScaledAdd::bytes(n_); }
  int in_place_input() const override { return 0; }

 private:
  ScaledAdd op_;
  Activation act_;
  uint32_t n_;
  float alpha_, beta_;
};

}  // namespace

void register_scaled_add_ops(engine::OpRegistry& r) {
  // Each op's attribute keys (numbers, then text): what its constructor reads, nothing else.
  r.add("scaled_add", factory<ScaledAddOp>(), {{"alpha", "beta"}, {"act"}});
}

}  // namespace kernels
