// SPDX-License-Identifier: MIT
#include <cmath>
#include <limits>
#include <vector>

#include "kernels/attention.h"

namespace kernels {

void attention_ref(uint32_t batch, uint32_t heads, uint32_t q_len, uint32_t kv_len, uint32_t head_dim,
                   const HostSequence& q, const HostSequence& k, const HostSequence& v, float* out,
                   uint32_t out_offset, uint32_t out_ld, uint32_t out_bs, const float* mask, uint32_t mask_ld,
                   float scale) {
  auto bs = [](const HostSequence& s, uint32_t len) { return s.batch_stride ? s.batch_stride : len * s.ld; };
  const uint32_t qbs = bs(q, q_len), kbs = bs(k, kv_len), vbs = bs(v, kv_len);
  if (!out_bs) out_bs = q_len * out_ld;
  const double sc = scale != 0.f ? double(scale) : 1.0 / std::sqrt(double(head_dim));
  std::vector<double> s(kv_len);
  for (uint32_t b = 0; b < batch; ++b)
    for (uint32_t h = 0; h < heads; ++h)
      for (uint32_t i = 0; i < q_len; ++i) {
        double mx = -std::numeric_limits<double>::infinity();
        bool any_nan = false;
        for (uint32_t j = 0; j < kv_len; ++j) {
          double d = 0;
          for (uint32_t c = 0; c < head_dim; ++c)
            d += double(q.data[q.offset + size_t(b) * qbs + size_t(i) * q.ld + h * head_dim + c]) *
                 k.data[k.offset + size_t(b) * kbs + size_t(j) * k.ld + h * head_dim + c];
          s[j] = d * sc;
          const bool keep = !mask || mask[size_t(b) * mask_ld + j] <= 0.5f;
          if (keep) {
            any_nan |= std::isnan(s[j]);
            mx = std::max(mx, s[j]);
          }
        }
        double sum = 0;
        for (uint32_t j = 0; j < kv_len; ++j) {
          const bool keep = !mask || mask[size_t(b) * mask_ld + j] <= 0.5f;
          s[j] = keep ? std::exp(s[j] - mx) : 0.0;
          sum += s[j];
        }
        const bool row_nan = any_nan || !(sum > 0);
        for (uint32_t c = 0; c < head_dim; ++c) {
          double o = 0;
          for (uint32_t j = 0; j < kv_len; ++j)
            o += s[j] * v.data[v.offset + size_t(b) * vbs + size_t(j) * v.ld + h * head_dim + c];
          out[out_offset + size_t(b) * out_bs + size_t(i) * out_ld + h * head_dim + c] =
              row_nan ? std::numeric_limits<float>::quiet_NaN() : static_cast<float>(o / sum);
        }
      }
}

}  // namespace kernels
