// SPDX-License-Identifier: MIT
#include "kernels/layernorm.h"

#include <algorithm>

#include "engine/error.h"
#include "kernels/launch.h"
#include "kernels/op_adapter.h"
#include "vmp_shaders.h"

namespace kernels {

using engine::BindingKind;
constexpr uint32_t kLocal = 64;

namespace {
void check_device(const engine::Device& device) {
  const engine::Caps& c = device.caps();
  if (!c.has_subgroup_ops(VK_SUBGROUP_FEATURE_BASIC_BIT | VK_SUBGROUP_FEATURE_ARITHMETIC_BIT))
    VMP_FAIL("layernorm needs subgroup arithmetic in compute shaders, which " + c.name + " lacks");
  if (kLocal % c.subgroup_size) VMP_FAIL("layernorm: subgroup size does not divide the workgroup");
}
}  // namespace

LayerNorm::LayerNorm(engine::Device& device) : device_(device) { check_device(device); }

void LayerNorm::record(engine::Stream& s, const LayerNormArgs& a) const {
  const uint32_t ldx = a.ldx ? a.ldx : a.C, ldo = a.ldo ? a.ldo : a.C;
  if (a.rows == 0 || a.C == 0 || a.C % 4) VMP_FAIL("layernorm: rows must be positive and C a positive multiple of 4");
  if (ldx % 4 || ldo % 4 || ldx < a.C || ldo < a.C) VMP_FAIL("layernorm: row strides must be multiples of 4, >= C");
  const bool needs_mod = a.mode == NormMode::affine || a.mode == NormMode::adain;
  if (needs_mod && (!a.gamma || !a.beta)) VMP_FAIL("layernorm: affine and adain modes need gamma and beta");
  if ((a.gamma_off | a.beta_off | a.mod_ld) % 4) VMP_FAIL("layernorm: gamma/beta offsets must be multiples of 4");
  if (a.mode == NormMode::adain && a.rows_per_sample == 0) VMP_FAIL("layernorm: rows_per_sample must be positive");
  if (a.residual_repeat == 0 || a.rows % a.residual_repeat) VMP_FAIL("layernorm: residual_repeat must divide rows");
  const uint64_t x_need = (uint64_t(a.rows - 1) * ldx + a.C) * 4, o_need = (uint64_t(a.rows - 1) * ldo + a.C) * 4;
  const uint64_t r_need = (uint64_t(a.rows / a.residual_repeat - 1) * ldx + a.C) * 4;
  if (a.x.range < x_need || a.out.range < o_need || (a.residual && a.residual->range < r_need))
    VMP_FAIL("layernorm: x, residual or out is smaller than rows x C");
  if (needs_mod) {
    const uint32_t samples = a.mode == NormMode::adain ? (a.rows + a.rows_per_sample - 1) / a.rows_per_sample : 1;
    const uint64_t rows = a.mode == NormMode::adain ? uint64_t(samples - 1) * a.mod_ld : 0;
    if (a.gamma->range < (rows + a.gamma_off + a.C) * 4 || a.beta->range < (rows + a.beta_off + a.C) * 4)
      VMP_FAIL("layernorm: gamma or beta binding is too small");
  }
  LayerNormPush p{a.rows, a.C, ldx, ldo, static_cast<uint32_t>(a.mode), a.residual ? 1u : 0u, a.eps,
                  a.mode == NormMode::adain ? a.rows_per_sample : 1u, a.gamma_off, a.beta_off,
                  a.mode == NormMode::adain ? a.mod_ld : 0u, a.residual_repeat};
  const uint32_t rows_per_group = kLocal / device_.caps().subgroup_size;
  // The mode and the residual are fixed per pipeline (layernorm.comp, vmp_flags).
  const engine::Pipeline& pipeline = device_.pipeline(engine::PipelineDesc{
      &shaders::layernorm,
      {BindingKind::texel_rgba32f, BindingKind::texel_rgba32f, BindingKind::texel_rgba32f, BindingKind::texel_rgba32f,
       BindingKind::storage},
      sizeof(LayerNormPush), {kLocal, 1, 1}, epilogue_spec(0, p.mode | (p.has_res << 2))});
  s.dispatch(pipeline, {a.x, a.residual ? *a.residual : a.x, needs_mod ? *a.gamma : a.x, needs_mod ? *a.beta : a.x, a.out}, p,
             engine::grid_1d(device_, a.rows, rows_per_group));
}

// The graph ops on these launchers: engine::OpKernel adapters, each with what it computes, and
// their registration, which kernels::register_ops() calls.

namespace {

using namespace adapter;

// layernorm: attr mode
//   affine (default): (x, gamma [C], beta [C] [, residual])
//   plain / rms:      (x [, residual])         rms = normalize_2nd_moment (eps 1e-8 in StyleGAN)
//   adain:            (x [B, T, C], mod [B, 2C] [, residual]): x_hat (1 + mod[:, :C]) + mod[:, C:]
// and attrs eps, residual. The residual is x's shape, or [B, 1, C] for x [B, T, C]: added to each of the T tokens.
class LayerNormOp : public engine::OpKernel {
 public:
  LayerNormOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    residual_ = n.attrs.number("residual", 0) != 0;
    const std::string mode = n.attrs.string("mode", "affine");
    if (mode == "affine") args_.mode = NormMode::affine;
    else if (mode == "plain") args_.mode = NormMode::plain;
    else if (mode == "rms") args_.mode = NormMode::rms;
    else if (mode == "adain") args_.mode = NormMode::adain;
    else VMP_FAIL("unknown layernorm mode '" + mode + "'");
    params_ = args_.mode == NormMode::affine ? 2 : args_.mode == NormMode::adain ? 1 : 0;
    const size_t want = 1 + params_ + (residual_ ? 1 : 0);
    expect_arity(n, want, want, 1);
    const TensorDesc& x = in_desc(g, n, 0);
    expect_same(x, out_desc(g, n, 0));
    if (x.last() % 4) VMP_FAIL("layernorm needs a channel count that is a multiple of 4");
    if (args_.mode == NormMode::affine &&
        (in_desc(g, n, 1).elements() != x.last() || in_desc(g, n, 2).elements() != x.last()))
      VMP_FAIL("gamma and beta must hold " + std::to_string(x.last()) + " values");
    if (args_.mode == NormMode::adain) {
      const TensorDesc& m = in_desc(g, n, 1);
      if (x.shape.size() != 3 || m.rows() != x.shape[0] || m.last() != 2 * x.last())
        VMP_FAIL("adain needs x [B, T, C] and a modulation [B, 2C]");
      args_.rows_per_sample = x.shape[1];
      args_.gamma_off = 0;
      args_.beta_off = x.last();
      args_.mod_ld = m.row_stride();
    }
    if (residual_) {
      const TensorDesc& r = in_desc(g, n, want - 1);
      if (x.shape.size() == 3 && r.shape.size() == 3 && r.shape[0] == x.shape[0] && r.shape[1] == 1 &&
          r.shape[2] == x.shape[2])
        args_.residual_repeat = x.shape[1];
      else
        expect_same(r, x);
    }
    args_.rows = static_cast<uint32_t>(x.rows());
    args_.C = x.last();
    args_.eps = static_cast<float>(n.attrs.number("eps", args_.mode == NormMode::rms ? 1e-8 : 1e-5));
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    LayerNormArgs a = args_;
    a.x = in[0].binding;
    a.out = out[0].binding;
    a.residual = residual_ ? &in.back().binding : nullptr;
    if (params_ == 2) {
      a.gamma = &in[1].binding;
      a.beta = &in[2].binding;
    } else if (params_ == 1) {
      a.gamma = a.beta = &in[1].binding;
    }
    op_.record(s, a);
  }
  double bytes() const override { return LayerNorm::bytes(args_); }

 private:
  LayerNorm op_;
  LayerNormArgs args_;
  size_t params_ = 0;
  bool residual_ = false;
};

}  // namespace

void register_layernorm_ops(engine::OpRegistry& r) {
  // Each op's attribute keys (numbers, then text): what its constructor reads, nothing else.
  r.add("layernorm", factory<LayerNormOp>(), {{"eps", "residual"}, {"mode"}});
}

}  // namespace kernels
