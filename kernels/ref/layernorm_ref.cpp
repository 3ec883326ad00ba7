// SPDX-License-Identifier: MIT
#include <cmath>

#include "kernels/layernorm.h"

namespace kernels {

void layernorm_ref(const LayerNormArgs& a, const float* x, const float* residual, const float* gamma, const float* beta,
                   float* out) {
  const uint32_t ldx = a.ldx ? a.ldx : a.C, ldo = a.ldo ? a.ldo : a.C;
  for (uint32_t r = 0; r < a.rows; ++r) {
    auto in = [&](uint32_t c) {
      return double(x[size_t(r) * ldx + c]) + (residual ? double(residual[size_t(r / a.residual_repeat) * ldx + c]) : 0.0);
    };
    double mean = 0, ss = 0;
    if (a.mode != NormMode::rms) {
      for (uint32_t c = 0; c < a.C; ++c) mean += in(c);
      mean /= a.C;
    }
    for (uint32_t c = 0; c < a.C; ++c) ss += (in(c) - mean) * (in(c) - mean);
    const double rstd = 1.0 / std::sqrt(ss / a.C + double(a.eps));
    const size_t s = a.mode == NormMode::adain ? size_t(r / a.rows_per_sample) * a.mod_ld : 0;
    for (uint32_t c = 0; c < a.C; ++c) {
      double y = (in(c) - mean) * rstd;
      if (a.mode == NormMode::affine) y = y * gamma[a.gamma_off + c] + beta[a.beta_off + c];
      if (a.mode == NormMode::adain) y = y * (1.0 + gamma[s + a.gamma_off + c]) + beta[s + a.beta_off + c];
      out[size_t(r) * ldo + c] = static_cast<float>(y);
    }
  }
}

}  // namespace kernels
