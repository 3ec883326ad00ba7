// SPDX-License-Identifier: MIT
#include "kernels/conv2d.h"

namespace kernels {

void conv2d_ref(const Conv2dShape& s, const float* x, const float* w, const float* bias, const float* residual,
                float* out, const Epilogue& ep) {
  const uint32_t cp = round_up4(s.Cin), ldo = round_up4(s.Cout), Ho = s.Ho(), Wo = s.Wo();
  for (uint32_t n = 0; n < s.N; ++n)
    for (uint32_t oy = 0; oy < Ho; ++oy)
      for (uint32_t ox = 0; ox < Wo; ++ox)
        for (uint32_t co = 0; co < s.Cout; ++co) {
          double acc = bias ? bias[co] : 0.0;
          for (uint32_t ky = 0; ky < s.KH; ++ky)
            for (uint32_t kx = 0; kx < s.KW; ++kx) {
              const int iy = int(oy * s.stride + ky) - int(s.pad), ix = int(ox * s.stride + kx) - int(s.pad);
              if (iy < 0 || iy >= int(s.H) || ix < 0 || ix >= int(s.W)) continue;
              const float* px = x + ((size_t(n) * s.H + iy) * s.W + ix) * cp;
              for (uint32_t ci = 0; ci < s.Cin; ++ci)
                acc += double(px[ci]) * w[((size_t(co) * s.Cin + ci) * s.KH + ky) * s.KW + kx];
            }
          const size_t at = ((size_t(n) * Ho + oy) * Wo + ox) * ldo + co;
          float v;
          if (residual && ep.act_after_residual) {
            v = activate_ref(static_cast<float>(acc + residual[at]), ep);
          } else {
            v = activate_ref(static_cast<float>(acc), ep);
            if (residual) v = static_cast<float>(double(v) + residual[at]);
          }
          out[at] = v;
        }
}

}  // namespace kernels
