// SPDX-License-Identifier: MIT
#include <algorithm>
#include <limits>

#include "kernels/gemm.h"
#include "kernels/pool.h"

namespace kernels {

void maxpool2d_ref(const MaxPoolShape& s, const float* x, float* out) {
  const uint32_t cp = round_up4(s.C), Ho = s.Ho(), Wo = s.Wo();
  for (uint32_t n = 0; n < s.N; ++n)
    for (uint32_t oy = 0; oy < Ho; ++oy)
      for (uint32_t ox = 0; ox < Wo; ++ox)
        for (uint32_t c = 0; c < cp; ++c) {
          float m = -std::numeric_limits<float>::max();
          for (uint32_t ky = 0; ky < s.KH; ++ky)
            for (uint32_t kx = 0; kx < s.KW; ++kx) {
              const int iy = int(oy * s.stride + ky) - int(s.pad), ix = int(ox * s.stride + kx) - int(s.pad);
              if (iy < 0 || ix < 0 || iy >= int(s.H) || ix >= int(s.W)) continue;
              m = std::max(m, x[((size_t(n) * s.H + size_t(iy)) * s.W + size_t(ix)) * cp + c]);
            }
          out[((size_t(n) * Ho + oy) * Wo + ox) * cp + c] = m;
        }
}

}  // namespace kernels
