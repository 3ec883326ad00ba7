// SPDX-License-Identifier: MIT
#include "kernels/layernorm.h"

#include <algorithm>

#include "engine/error.h"
#include "vmp_shaders.h"

namespace kernels {

using engine::BindingKind;
constexpr uint32_t kLocal = 64;

namespace {
const engine::Pipeline& make_pipeline(engine::Device& device) {
  const engine::Caps& c = device.caps();
  if (!c.has_subgroup_ops(VK_SUBGROUP_FEATURE_BASIC_BIT | VK_SUBGROUP_FEATURE_ARITHMETIC_BIT))
    VMP_FAIL("layernorm needs subgroup arithmetic in compute shaders, which " + c.name + " lacks");
  if (kLocal % c.subgroup_size) VMP_FAIL("layernorm: subgroup size does not divide the workgroup");
  return device.pipeline(engine::PipelineDesc{
      &shaders::layernorm,
      {BindingKind::texel_rgba32f, BindingKind::texel_rgba32f, BindingKind::texel_rgba32f, BindingKind::texel_rgba32f,
       BindingKind::storage},
      sizeof(LayerNormPush),
      {kLocal, 1, 1},
      {}});
}
}  // namespace

LayerNorm::LayerNorm(engine::Device& device) : device_(device), pipeline_(make_pipeline(device)) {}

void LayerNorm::record(engine::Stream& s, const LayerNormArgs& a) const {
  const uint32_t ldx = a.ldx ? a.ldx : a.C, ldo = a.ldo ? a.ldo : a.C;
  if (a.rows == 0 || a.C == 0 || a.C % 4) VMP_FAIL("layernorm: rows must be positive and C a positive multiple of 4");
  if (ldx % 4 || ldo % 4 || ldx < a.C || ldo < a.C) VMP_FAIL("layernorm: row strides must be multiples of 4, >= C");
  const bool needs_mod = a.mode == NormMode::affine || a.mode == NormMode::adain;
  if (needs_mod && (!a.gamma || !a.beta)) VMP_FAIL("layernorm: affine and adain modes need gamma and beta");
  if ((a.gamma_off | a.beta_off | a.mod_ld) % 4) VMP_FAIL("layernorm: gamma/beta offsets must be multiples of 4");
  if (a.mode == NormMode::adain && a.rows_per_sample == 0) VMP_FAIL("layernorm: rows_per_sample must be positive");
  const uint64_t x_need = (uint64_t(a.rows - 1) * ldx + a.C) * 4, o_need = (uint64_t(a.rows - 1) * ldo + a.C) * 4;
  if (a.x.range < x_need || a.out.range < o_need || (a.residual && a.residual->range < x_need))
    VMP_FAIL("layernorm: x, residual or out is smaller than rows x C");
  if (needs_mod) {
    const uint32_t samples = a.mode == NormMode::adain ? (a.rows + a.rows_per_sample - 1) / a.rows_per_sample : 1;
    const uint64_t rows = a.mode == NormMode::adain ? uint64_t(samples - 1) * a.mod_ld : 0;
    if (a.gamma->range < (rows + a.gamma_off + a.C) * 4 || a.beta->range < (rows + a.beta_off + a.C) * 4)
      VMP_FAIL("layernorm: gamma or beta binding is too small");
  }
  LayerNormPush p{a.rows, a.C, ldx, ldo, static_cast<uint32_t>(a.mode), a.residual ? 1u : 0u, a.eps,
                  a.mode == NormMode::adain ? a.rows_per_sample : 1u, a.gamma_off, a.beta_off,
                  a.mode == NormMode::adain ? a.mod_ld : 0u};
  const uint32_t rows_per_group = kLocal / device_.caps().subgroup_size;
  s.dispatch(pipeline_, {a.x, a.residual ? *a.residual : a.x, needs_mod ? *a.gamma : a.x, needs_mod ? *a.beta : a.x, a.out}, p,
             engine::grid_1d(device_, a.rows, rows_per_group));
}

}  // namespace kernels
