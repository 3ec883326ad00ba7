// SPDX-License-Identifier: MIT
#include <algorithm>
#include <cmath>

#include "kernels/crop.h"

namespace kernels {

void crop_image_ref(const uint8_t* bgr, uint32_t width, uint32_t height, const std::vector<CropAffine>& crops,
                    const CropOptions& o, float* out) {
  const uint32_t S = o.size;
  for (size_t n = 0; n < crops.size(); ++n) {
    const auto& m = crops[n].m;
    const uint8_t* frame = bgr + size_t(crops[n].frame) * width * height * 3;
    auto at = [&](int x, int y, int c) -> double {
      if (o.replicate) {
        x = std::clamp(x, 0, int(width) - 1);
        y = std::clamp(y, 0, int(height) - 1);
      } else if (x < 0 || y < 0 || x >= int(width) || y >= int(height)) {
        return 0.0;
      }
      return frame[(size_t(y) * width + size_t(x)) * 3 + size_t(2 - c)];  // RGB from BGR
    };
    for (uint32_t v = 0; v < S; ++v)
      for (uint32_t u = 0; u < S; ++u) {
        const double x = double(m[0]) * u + double(m[1]) * v + m[2], y = double(m[3]) * u + double(m[4]) * v + m[5];
        const double fx = std::floor(x), fy = std::floor(y), ax = x - fx, ay = y - fy;
        const int x0 = int(fx), y0 = int(fy);
        float* px = out + ((n * S + v) * S + u) * 4;
        for (int c = 0; c < 3; ++c) {
          const double top = at(x0, y0, c) * (1 - ax) + at(x0 + 1, y0, c) * ax;
          const double bottom = at(x0, y0 + 1, c) * (1 - ax) + at(x0 + 1, y0 + 1, c) * ax;
          px[c] = static_cast<float>((top * (1 - ay) + bottom * ay) / 255.0 * o.scale + o.offset);
        }
        px[3] = 0.f;
      }
  }
}

}  // namespace kernels
