// SPDX-License-Identifier: MIT
#include "kernels/scaled_add.h"

namespace kernels {

void scaled_add_ref(const float* x, const float* y, float* out, size_t n, float alpha, float beta) {
  for (size_t i = 0; i < n; ++i)
    out[i] = static_cast<float>(double(alpha) * double(x[i]) + double(beta) * double(y[i]));
}

}  // namespace kernels
