// SPDX-License-Identifier: MIT
#include "kernels/sequence_ops.h"

#include <cmath>

#include "kernels/launch.h"
#include "vmp_shaders.h"

namespace kernels {

using engine::BindingKind;
constexpr BindingKind kTex = BindingKind::texel_rgba32f;

std::vector<float> positional_encoding_table(uint32_t length, uint32_t C) {
  std::vector<float> pe(size_t(length) * C);
  for (uint32_t p = 0; p < length; ++p)
    for (uint32_t i = 0; 2 * i < C; ++i) {
      const double angle = p * std::exp(-double(2 * i) * std::log(10000.0) / C);
      pe[size_t(p) * C + 2 * i] = static_cast<float>(std::sin(angle));
      if (2 * i + 1 < C) pe[size_t(p) * C + 2 * i + 1] = static_cast<float>(std::cos(angle));
    }
  return pe;
}

AddBroadcast::AddBroadcast(engine::Device& d)
    : device_(d), pipeline_(elementwise_pipeline(d, shaders::add_broadcast, {kTex, kTex, BindingKind::storage},
                                                 sizeof(AddBroadcastPush))) {}

void AddBroadcast::record(engine::Stream& s, const engine::Binding& x, const engine::Binding& y,
                          const engine::Binding& out, uint32_t n, uint32_t period, uint32_t y_off) const {
  require_quads("add_broadcast", {n, period, y_off});
  if (n == 0 || period == 0) VMP_FAIL("add_broadcast: n and period must be positive");
  require_floats("add_broadcast", "x", x, n);
  require_floats("add_broadcast", "out", out, n);
  require_floats("add_broadcast", "y", y, uint64_t(y_off) + period);
  s.dispatch(pipeline_, {x, y, out}, AddBroadcastPush{n / 4, period / 4, y_off / 4},
             engine::grid_1d(device_, n / 4, kLocalSize));
}

Reparameterize::Reparameterize(engine::Device& d)
    : device_(d), pipeline_(elementwise_pipeline(d, shaders::reparameterize, {kTex, kTex, kTex, BindingKind::storage},
                                                 sizeof(ReparameterizePush))) {}

void Reparameterize::record(engine::Stream& s, const engine::Binding& mu, const engine::Binding& logvar,
                            const engine::Binding& eps, const engine::Binding& z, const ReparameterizePush& p) const {
  require_quads("reparameterize", {p.C, p.mu_off, p.mu_ld, p.lv_off, p.lv_ld});
  if (p.B == 0 || p.C == 0) VMP_FAIL("reparameterize: empty shape");
  require_floats("reparameterize", "mu", mu, p.mu_off + uint64_t(p.B - 1) * p.mu_ld + p.C);
  require_floats("reparameterize", "logvar", logvar, p.lv_off + uint64_t(p.B - 1) * p.lv_ld + p.C);
  require_floats("reparameterize", "eps", eps, uint64_t(p.B) * p.C);
  require_floats("reparameterize", "z", z, uint64_t(p.B) * p.C);
  s.dispatch(pipeline_, {mu, logvar, eps, z}, p, engine::grid_1d(device_, uint64_t(p.B) * p.C / 4, kLocalSize));
}

MaskedMean::MaskedMean(engine::Device& d)
    : device_(d), pipeline_(elementwise_pipeline(d, shaders::masked_mean,
                                                 {kTex, BindingKind::texel_r32f, BindingKind::storage},
                                                 sizeof(MaskedMeanPush))) {}

void MaskedMean::record(engine::Stream& s, const engine::Binding& x, const engine::Binding& mask,
                        const engine::Binding& out, const MaskedMeanPush& p) const {
  require_quads("masked_mean", {p.C, p.sb, p.st});
  if (p.B == 0 || p.T == 0 || p.C == 0) VMP_FAIL("masked_mean: empty shape");
  require_floats("masked_mean", "x", x, uint64_t(p.B - 1) * p.sb + uint64_t(p.T - 1) * p.st + p.C);
  require_floats("masked_mean", "mask", mask, uint64_t(p.B) * p.T);
  require_floats("masked_mean", "out", out, uint64_t(p.B) * p.C);
  s.dispatch(pipeline_, {x, mask, out}, p, engine::grid_1d(device_, uint64_t(p.B) * p.C / 4, kLocalSize));
}

CopyRows::CopyRows(engine::Device& d)
    : device_(d),
      pipeline_(elementwise_pipeline(d, shaders::copy_rows, {kTex, BindingKind::storage}, sizeof(CopyRowsPush))) {}

void CopyRows::record(engine::Stream& s, const engine::Binding& src, const engine::Binding& dst,
                      const CopyRowsPush& p) const {
  require_quads("copy_rows", {p.C, p.src_off, p.ssb, p.sst, p.dst_off, p.dsb, p.dst});
  if (p.B == 0 || p.T == 0 || p.C == 0) VMP_FAIL("copy_rows: empty shape");
  require_floats("copy_rows", "src", src, p.src_off + uint64_t(p.B - 1) * p.ssb + uint64_t(p.T - 1) * p.sst + p.C);
  require_floats("copy_rows", "dst", dst, p.dst_off + uint64_t(p.B - 1) * p.dsb + uint64_t(p.T - 1) * p.dst + p.C);
  s.dispatch(pipeline_, {src, dst}, p, engine::grid_1d(device_, uint64_t(p.B) * p.T * p.C / 4, kLocalSize));
}

GateMix::GateMix(engine::Device& d)
    : device_(d),
      pipeline_(elementwise_pipeline(d, shaders::gate_mix, {kTex, kTex, kTex, BindingKind::storage}, sizeof(GateMixPush))) {}

void GateMix::record(engine::Stream& s, const engine::Binding& xs, const engine::Binding& xt, const engine::Binding& g,
                     const engine::Binding& out, uint32_t frames, uint32_t tokens, uint32_t C, uint32_t ldg) const {
  require_quads("gate_mix", {C, ldg});
  if (!frames || !tokens || !C || ldg < 2 * C) VMP_FAIL("gate_mix: empty shape or gate rows shorter than 2C");
  const uint64_t n = uint64_t(frames) * tokens * C;
  require_floats("gate_mix", "xs", xs, n);
  require_floats("gate_mix", "xt", xt, n);
  require_floats("gate_mix", "out", out, n);
  require_floats("gate_mix", "gate", g, uint64_t(frames - 1) * ldg + 2 * C);
  s.dispatch(pipeline_, {xs, xt, g, out}, GateMixPush{frames, tokens, C / 4, ldg / 4}, engine::grid_1d(device_, n / 4, kLocalSize));
}

}  // namespace kernels
