// SPDX-License-Identifier: MIT
#include <cmath>

#include "kernels/gemm.h"

namespace kernels {

float activate_ref(float v, const Epilogue& e) {
  const double x = v;
  switch (e.act) {
    case Activation::relu: return static_cast<float>(x > 0 ? x : 0.0);
    case Activation::gelu: return static_cast<float>(0.5 * x * (1.0 + std::erf(x / std::sqrt(2.0))));
    case Activation::leaky_gain: return static_cast<float>((x >= 0 ? x : double(e.slope) * x) * double(e.gain));
    case Activation::relu6: return static_cast<float>(x > 0 ? (x < 6 ? x : 6.0) : 0.0);  // NaN -> 0, as relu
    case Activation::sigmoid: return static_cast<float>(1.0 / (1.0 + std::exp(-x)));
    default: return v;
  }
}

void gemm_ref(const GemmShape& sh, const HostMatrix& a, const HostMatrix& b, float* c, uint32_t c_offset, uint32_t ldc,
              const uint32_t c_bs[3], const float* bias, const float* residual, const Epilogue& ep) {
  for (uint32_t z0 = 0; z0 < sh.batch[0]; ++z0)
    for (uint32_t z1 = 0; z1 < sh.batch[1]; ++z1)
      for (uint32_t z2 = 0; z2 < sh.batch[2]; ++z2) {
        const size_t ab = a.offset + size_t(z0) * a.batch_stride[0] + size_t(z1) * a.batch_stride[1] + size_t(z2) * a.batch_stride[2];
        const size_t bb = b.offset + size_t(z0) * b.batch_stride[0] + size_t(z1) * b.batch_stride[1] + size_t(z2) * b.batch_stride[2];
        const size_t cb = c_offset + size_t(z0) * c_bs[0] + size_t(z1) * c_bs[1] + size_t(z2) * c_bs[2];
        for (uint32_t m = 0; m < sh.M; ++m)
          for (uint32_t n = 0; n < sh.N; ++n) {
            double sum = 0;
            for (uint32_t k = 0; k < sh.K; ++k) {
              const double bv = sh.b_is_kn ? b.data[bb + size_t(k) * b.ld + n] : b.data[bb + size_t(n) * b.ld + k];
              sum += double(a.data[ab + size_t(m) * a.ld + k]) * bv;
            }
            double v = double(ep.alpha) * sum + (bias ? double(bias[n]) : 0.0);
            const size_t at = cb + size_t(m) * ldc + n;
            float out = activate_ref(static_cast<float>(v), ep);
            if (residual) out = static_cast<float>(double(out) + double(residual[at]));
            c[at] = out;
          }
      }
}

}  // namespace kernels
