// SPDX-License-Identifier: MIT
#include <algorithm>
#include <cmath>

#include "kernels/gemm.h"
#include "kernels/resize.h"

namespace kernels {

void upsample_bilinear_ref(const float* x, float* out, uint32_t N, uint32_t h, uint32_t w, uint32_t H, uint32_t W,
                           uint32_t C) {
  const uint32_t cp = round_up4(C);
  // PyTorch's source coordinate for align_corners=False: (dst + 0.5) * in / out - 0.5, not below 0.
  auto source = [](uint32_t dst, uint32_t in, uint32_t out_size, uint32_t& i0, uint32_t& i1, double& frac) {
    const double src = std::max((dst + 0.5) * double(in) / double(out_size) - 0.5, 0.0);
    i0 = std::min(static_cast<uint32_t>(src), in - 1);
    i1 = std::min(i0 + 1, in - 1);
    frac = src - i0;
  };
  for (uint32_t n = 0; n < N; ++n)
    for (uint32_t y = 0; y < H; ++y)
      for (uint32_t xo = 0; xo < W; ++xo) {
        uint32_t y0, y1, x0, x1;
        double fy, fx;
        source(y, h, H, y0, y1, fy);
        source(xo, w, W, x0, x1, fx);
        auto at = [&](uint32_t yy, uint32_t xx, uint32_t c) { return double(x[((size_t(n) * h + yy) * w + xx) * cp + c]); };
        for (uint32_t c = 0; c < cp; ++c) {
          const double top = at(y0, x0, c) * (1 - fx) + at(y0, x1, c) * fx;
          const double bottom = at(y1, x0, c) * (1 - fx) + at(y1, x1, c) * fx;
          out[((size_t(n) * H + y) * W + xo) * cp + c] = static_cast<float>(top * (1 - fy) + bottom * fy);
        }
      }
}

}  // namespace kernels
