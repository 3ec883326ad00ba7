// SPDX-License-Identifier: MIT
#include "kernels/scaled_add.h"

namespace kernels {

void scaled_add_ref(const float* x, const float* y, float* out, size_t n, float alpha, float beta, Activation act) {
  Epilogue e;
  e.act = act;
  for (size_t i = 0; i < n; ++i)
    out[i] = activate_ref(static_cast<float>(double(alpha) * double(x[i]) + double(beta) * double(y[i])), e);
}

}  // namespace kernels
