// SPDX-License-Identifier: MIT
#include "kernels/gemm.h"
#include "kernels/pad.h"

namespace kernels {

void pad_ref(const PadShape& s, const float* x, float* out) {
  const uint32_t ci = round_up4(s.C), co = round_up4(s.Co());
  for (uint32_t n = 0; n < s.N; ++n)
    for (uint32_t y = 0; y < s.Ho(); ++y)
      for (uint32_t xo = 0; xo < s.Wo(); ++xo)
        for (uint32_t c = 0; c < co; ++c) {
          const int iy = int(y) - int(s.top), ix = int(xo) - int(s.left), ic = int(c) - int(s.front);
          const bool inside = iy >= 0 && iy < int(s.H) && ix >= 0 && ix < int(s.W) && ic >= 0 && ic < int(s.C) && c < s.Co();
          out[((size_t(n) * s.Ho() + y) * s.Wo() + xo) * co + c] =
              inside ? x[((size_t(n) * s.H + size_t(iy)) * s.W + size_t(ix)) * ci + size_t(ic)] : 0.f;
        }
}

}  // namespace kernels
