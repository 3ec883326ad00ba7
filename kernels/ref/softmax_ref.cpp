// SPDX-License-Identifier: MIT
#include <cmath>
#include <limits>

#include "kernels/softmax.h"

namespace kernels {

void softmax_ref(const float* x, float* out, uint32_t rows, uint32_t L, uint32_t ld, float scale, const float* mask,
                 uint32_t rows_per_batch, uint32_t ldm) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (uint32_t r = 0; r < rows; ++r) {
    const float* m = mask ? mask + size_t(r / rows_per_batch) * ldm : nullptr;
    auto keep = [&](uint32_t j) { return !m || m[j] <= 0.5f; };
    double mx = -std::numeric_limits<double>::infinity();
    bool any_nan = false;
    for (uint32_t j = 0; j < L; ++j)
      if (keep(j)) {
        const double v = double(x[size_t(r) * ld + j] * scale);
        any_nan |= std::isnan(v);
        mx = std::max(mx, v);
      }
    double sum = 0;
    for (uint32_t j = 0; j < L; ++j)
      if (keep(j)) sum += std::exp(double(x[size_t(r) * ld + j] * scale) - mx);
    const bool row_nan = any_nan || !(sum > 0);
    for (uint32_t j = 0; j < ld; ++j) {
      double p = 0;
      if (j < L) p = row_nan ? nan : (keep(j) ? std::exp(double(x[size_t(r) * ld + j] * scale) - mx) / sum : 0.0);
      out[size_t(r) * ld + j] = static_cast<float>(p);
    }
  }
}

}  // namespace kernels
