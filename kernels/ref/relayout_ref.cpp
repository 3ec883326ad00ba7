// SPDX-License-Identifier: MIT
#include "kernels/gemm.h"
#include "kernels/relayout.h"

namespace kernels {

void depth_to_space_ref(const float* x, float* out, uint32_t N, uint32_t H, uint32_t W, uint32_t C, uint32_t b) {
  const uint32_t ci = round_up4(C * b * b), co = round_up4(C);
  for (uint32_t n = 0; n < N; ++n)
    for (uint32_t y = 0; y < H * b; ++y)
      for (uint32_t xo = 0; xo < W * b; ++xo)
        for (uint32_t c = 0; c < co; ++c) {
          const size_t src = ((size_t(n) * H + y / b) * W + xo / b) * ci + ((y % b) * b + xo % b) * C + c;
          out[((size_t(n) * H * b + y) * W * b + xo) * co + c] = c < C ? x[src] : 0.f;
        }
}

void reshape_ref(const float* x, float* out, uint64_t elements, uint32_t cin, uint32_t cout) {
  const uint32_t pi = round_up4(cin), po = round_up4(cout);
  const uint64_t rows = elements / cout;
  for (uint64_t r = 0; r < rows; ++r)
    for (uint32_t c = 0; c < po; ++c) {
      const uint64_t e = r * cout + c;
      out[r * po + c] = c < cout ? x[(e / cin) * pi + e % cin] : 0.f;
    }
}

}  // namespace kernels
