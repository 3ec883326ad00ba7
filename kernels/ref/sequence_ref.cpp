// SPDX-License-Identifier: MIT
#include <algorithm>
#include <cmath>

#include "kernels/sequence.h"

namespace kernels {

void add_broadcast_ref(const float* x, const float* y, float* out, uint32_t n, uint32_t period, uint32_t y_off) {
  for (uint32_t i = 0; i < n; ++i) out[i] = x[i] + y[y_off + i % period];
}

void reparameterize_ref(const float* mu, const float* logvar, const float* eps, float* z, const ReparameterizePush& p) {
  for (uint32_t b = 0; b < p.B; ++b)
    for (uint32_t c = 0; c < p.C; ++c)
      z[size_t(b) * p.C + c] = static_cast<float>(double(mu[p.mu_off + size_t(b) * p.mu_ld + c]) +
                                                  std::exp(0.5 * logvar[p.lv_off + size_t(b) * p.lv_ld + c]) *
                                                      double(eps[size_t(b) * p.C + c]));
}

void masked_mean_ref(const float* x, const float* mask, float* out, const MaskedMeanPush& p) {
  for (uint32_t b = 0; b < p.B; ++b)
    for (uint32_t c = 0; c < p.C; ++c) {
      double sum = 0, count = 0;
      for (uint32_t t = 0; t < p.T; ++t)
        if (mask[size_t(b) * p.T + t] > 0.5f) {
          sum += x[size_t(b) * p.sb + size_t(t) * p.st + c];
          count += 1;
        }
      out[size_t(b) * p.C + c] = static_cast<float>(sum / count);
    }
}

void copy_rows_ref(const float* src, float* dst, const CopyRowsPush& p) {
  for (uint32_t b = 0; b < p.B; ++b)
    for (uint32_t t = 0; t < p.T; ++t)
      for (uint32_t c = 0; c < p.C; ++c)
        dst[p.dst_off + size_t(b) * p.dsb + size_t(t) * p.dst + c] = src[p.src_off + size_t(b) * p.ssb + size_t(t) * p.sst + c];
}

void gate_mix_ref(const float* xs, const float* xt, const float* g, float* out, uint32_t frames, uint32_t tokens,
                  uint32_t C, uint32_t ldg) {
  for (uint32_t f = 0; f < frames; ++f)
    for (uint32_t c = 0; c < C; ++c) {
      const double s = g[size_t(f) * ldg + 2 * c], t = g[size_t(f) * ldg + 2 * c + 1], m = std::max(s, t);
      const double es = std::exp(s - m), et = std::exp(t - m), a0 = es / (es + et), a1 = et / (es + et);
      for (uint32_t n = 0; n < tokens; ++n) {
        const size_t i = (size_t(f) * tokens + n) * C + c;
        out[i] = static_cast<float>(xs[i] * a0 + xt[i] * a1);
      }
    }
}

}  // namespace kernels
