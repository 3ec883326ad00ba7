// SPDX-License-Identifier: MIT
#include "kernels/copy.h"

namespace kernels {

void copy_ref(const float* src, float* dst, size_t n) {
  for (size_t i = 0; i < n; ++i) dst[i] = src[i];
}

}  // namespace kernels
