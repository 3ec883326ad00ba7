// SPDX-License-Identifier: MIT
#include <cmath>

#include "kernels/image.h"

namespace kernels {

void upsample_add_ref(const float* a, const float* b, float* out, uint32_t N, uint32_t H, uint32_t W, uint32_t C,
                      uint32_t f, Activation act) {
  const uint32_t cp = round_up4(C);
  Epilogue e;
  e.act = act;
  for (uint32_t n = 0; n < N; ++n)
    for (uint32_t y = 0; y < H; ++y)
      for (uint32_t x = 0; x < W; ++x)
        for (uint32_t c = 0; c < cp; ++c) {
          const size_t at = ((size_t(n) * H + y) * W + x) * cp + c;
          const size_t src = ((size_t(n) * (H / f) + y / f) * (W / f) + x / f) * cp + c;
          out[at] = activate_ref(a[at] + b[src], e);
        }
}

void adaptive_avgpool_ref(const float* x, float* out, uint32_t N, uint32_t H, uint32_t W, uint32_t C, uint32_t Ho,
                          uint32_t Wo) {
  const uint32_t cp = round_up4(C);
  for (uint32_t n = 0; n < N; ++n)
    for (uint32_t i = 0; i < Ho; ++i)
      for (uint32_t j = 0; j < Wo; ++j) {
        const uint32_t y0 = i * H / Ho, y1 = ((i + 1) * H + Ho - 1) / Ho, x0 = j * W / Wo, x1 = ((j + 1) * W + Wo - 1) / Wo;
        for (uint32_t c = 0; c < cp; ++c) {
          double s = 0;
          for (uint32_t y = y0; y < y1; ++y)
            for (uint32_t xx = x0; xx < x1; ++xx) s += x[((size_t(n) * H + y) * W + xx) * cp + c];
          out[((size_t(n) * Ho + i) * Wo + j) * cp + c] = static_cast<float>(s / ((y1 - y0) * (x1 - x0)));
        }
      }
}

void nchw_to_nhwc4_ref(const float* x, float* out, uint32_t N, uint32_t C, uint32_t H, uint32_t W) {
  const uint32_t cp = round_up4(C);
  for (uint32_t n = 0; n < N; ++n)
    for (uint32_t p = 0; p < H * W; ++p)
      for (uint32_t c = 0; c < cp; ++c)
        out[(size_t(n) * H * W + p) * cp + c] = c < C ? x[(size_t(n) * C + c) * H * W + p] : 0.f;
}

void image_to_tensor_ref(const uint8_t* bgr, float* out, uint32_t pixels) {
  const double mean[3] = {0.485, 0.456, 0.406}, stdev[3] = {0.229, 0.224, 0.225};
  for (uint32_t p = 0; p < pixels; ++p) {
    for (int c = 0; c < 3; ++c)  // out channel c (RGB) comes from byte 2 - c (BGR)
      out[size_t(p) * 4 + c] = static_cast<float>((bgr[size_t(p) * 3 + (2 - c)] / 255.0 - mean[c]) / stdev[c]);
    out[size_t(p) * 4 + 3] = 0.f;
  }
}

}  // namespace kernels
