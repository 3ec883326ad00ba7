// SPDX-License-Identifier: MIT
#include "kernels/activation.h"

namespace kernels {

void activation_ref(const float* x, float* out, size_t n, const Epilogue& act) {
  for (size_t i = 0; i < n; ++i) out[i] = activate_ref(x[i], act);
}

}  // namespace kernels
