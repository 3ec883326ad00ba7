// SPDX-License-Identifier: MIT
#include <algorithm>
#include <cmath>
#include <vector>

#include "kernels/gemm.h"
#include "kernels/keypoints.h"

namespace kernels {

void heatmap_keypoints_ref(const float* maps, float* out, uint32_t F, uint32_t H, uint32_t W, uint32_t J, float beta,
                           bool relative, uint32_t ldo) {
  const uint32_t jp = round_up4(J);
  if (!ldo) ldo = round_up4(2 * J);
  std::vector<double> xy(2 * J);
  for (uint32_t f = 0; f < F; ++f) {
    for (uint32_t j = 0; j < J; ++j) {
      auto cell = [&](uint32_t c) { return double(maps[(size_t(f) * H * W + c) * jp + j]); };
      double peak = -1e300, total = 0, x = 0, y = 0;
      for (uint32_t c = 0; c < H * W; ++c) peak = std::max(peak, cell(c));
      for (uint32_t c = 0; c < H * W; ++c) {
        const double e = std::exp(double(beta) * (cell(c) - peak));
        total += e;
        x += e * ((c % W + 0.5) / W * 2 - 1);
        y += e * ((c / W + 0.5) / H * 2 - 1);
      }
      xy[2 * j] = x / total, xy[2 * j + 1] = y / total;
    }
    float* row = out + size_t(f) * ldo;
    for (uint32_t j = 0; j < J; ++j) {
      const uint32_t slot = relative ? (j == 0 ? J - 1 : j - 1) : j;
      const double ox = relative && j ? xy[0] : 0, oy = relative && j ? xy[1] : 0;
      row[2 * slot] = static_cast<float>(xy[2 * j] - ox);
      row[2 * slot + 1] = static_cast<float>(xy[2 * j + 1] - oy);
    }
  }
}

}  // namespace kernels
