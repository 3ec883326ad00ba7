// SPDX-License-Identifier: MIT
#include "kernels/depthwise.h"

namespace kernels {

void depthwise_conv2d_ref(const DepthwiseShape& s, const float* x, const float* w, const float* bias, float* out,
                          Activation act) {
  const uint32_t cp = round_up4(s.C), Ho = s.Ho(), Wo = s.Wo();
  Epilogue e;
  e.act = act;
  for (uint32_t n = 0; n < s.N; ++n)
    for (uint32_t oy = 0; oy < Ho; ++oy)
      for (uint32_t ox = 0; ox < Wo; ++ox)
        for (uint32_t c = 0; c < cp; ++c) {
          float& o = out[((size_t(n) * Ho + oy) * Wo + ox) * cp + c];
          if (c >= s.C) {
            o = 0.f;
            continue;
          }
          double acc = bias ? bias[c] : 0.0;
          for (uint32_t ky = 0; ky < s.KH; ++ky)
            for (uint32_t kx = 0; kx < s.KW; ++kx) {
              const int iy = int(oy * s.stride + ky) - int(s.pad_y), ix = int(ox * s.stride + kx) - int(s.pad_x);
              if (iy < 0 || ix < 0 || iy >= int(s.H) || ix >= int(s.W)) continue;
              acc += double(x[((size_t(n) * s.H + size_t(iy)) * s.W + size_t(ix)) * cp + c]) *
                     double(w[(size_t(ky) * s.KW + kx) * cp + c]);
            }
          o = activate_ref(static_cast<float>(acc), e);
        }
}

}  // namespace kernels
