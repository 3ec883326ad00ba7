// SPDX-License-Identifier: MIT
// GEMM / Linear:  C = act(alpha * A . op(B) + bias) + R, batched over up to three strided indices.
#pragma once
#include <cstdint>
#include <vector>

#include "engine/device.h"
#include "engine/stream.h"

namespace kernels {

// = VMP_ACT_* in common.glsl. relu6 and sigmoid are TFLite's RELU6 and LOGISTIC (BlazePose).
enum class Activation : uint32_t { none = 0, relu = 1, gelu = 2, leaky_gain = 3, relu6 = 4, sigmoid = 5 };

struct Epilogue {
  Activation act = Activation::none;
  float alpha = 1.f;   // scales A . op(B) before the bias
  float slope = 0.2f;  // leaky_gain: negative slope
  float gain = 1.f;    // leaky_gain: output gain (StyleGAN uses sqrt(2))
  // With a residual: act(x + residual) instead of act(x) + residual (ResNet blocks). conv2d only.
  bool act_after_residual = false;
};

// A matrix inside a buffer: element (batch z0,z1,z2; row r; column c) lives at float index
// offset + z0*batch_stride[0] + z1*batch_stride[1] + z2*batch_stride[2] + r*ld + c.
// offset, ld and the batch strides must be multiples of 4 (one texel); the kernel checks it.
struct MatrixView {
  engine::Binding binding;
  uint32_t offset = 0;
  uint32_t ld = 0;
  uint32_t batch_stride[3] = {0, 0, 0};
};

struct GemmShape {
  uint32_t M = 0, N = 0, K = 0;
  uint32_t batch[3] = {1, 1, 1};
  bool b_is_kn = false;  // false: B is [N, K] (a PyTorch Linear weight: C = A W^T); true: B is [K, N]
};

struct GemmPush {  // mirrors `Push` in shaders/gemm.comp and gemm_simple.comp
  uint32_t M, N, K, lda, ldb, ldc, batch1, batch2;
  uint32_t sa[3], sb[3], sc[3];
  uint32_t a_off, b_off, c_off;
  float alpha, slope, gain;
  uint32_t wn, act, flags;
};
static_assert(sizeof(GemmPush) == 104 && sizeof(GemmPush) <= 128, "push block layout");

class Gemm {
 public:
  enum class Variant { automatic, subgroup, simple };

  explicit Gemm(engine::Device& device, Variant variant = Variant::automatic);
  // `bias` (N floats) and `residual` (laid out exactly like C, in its own binding) are optional.
  void record(engine::Stream& s, const GemmShape& shape, const MatrixView& a, const MatrixView& b,
              const MatrixView& c, const engine::Binding* bias = nullptr, const engine::Binding* residual = nullptr,
              const Epilogue& epilogue = {}) const;

  Variant variant() const { return variant_; }
  uint32_t subgroup_size() const { return sgs_; }
  static double flops(const GemmShape& s) {
    return 2.0 * s.M * s.N * s.K * s.batch[0] * s.batch[1] * s.batch[2];
  }

 private:
  const engine::SpirvBlob* blob(bool b_is_kn, bool ragged) const;

  engine::Device& device_;
  Variant variant_;
  uint32_t sgs_ = 0;
};

// Linear layer on rows: y[M, N] = act(x[M, K] . W[N, K]^T + b) (+ residual), PyTorch's weight layout.
// Row strides default to the widths rounded up to 4.
struct LinearArgs {
  uint32_t M, N, K;
  engine::Binding x, weight, y;
  const engine::Binding* bias = nullptr;
  const engine::Binding* residual = nullptr;
  uint32_t ldx = 0, ldw = 0, ldy = 0;
  Epilogue epilogue = {};
};
void record_linear(const Gemm& gemm, engine::Stream& s, const LinearArgs& args);

inline uint32_t round_up4(uint32_t v) { return (v + 3u) & ~3u; }

// A Linear layer with its weights on the device: y[rows, out] = act(x[rows, in] . W^T + b) (+ residual).
// Takes W as a PyTorch state_dict stores it ([out, in], row-major) and keeps it transposed on the
// device ([in, out], rows padded to 4): streaming 4 rows of B per k-quad instead of 4*SGS strided
// rows runs about 1.5x faster on lavapipe at K = 1024 (the hardware prefetchers keep up).
class Linear {
 public:
  Linear(engine::Device& device, const Gemm& gemm, uint32_t in, uint32_t out, const float* weight,
         const float* bias = nullptr);
  // ldx / ldy default to in / out rounded up to 4.
  void record(engine::Stream& s, uint32_t rows, const engine::Binding& x, const engine::Binding& y,
              const Epilogue& epilogue = {}, const engine::Binding* residual = nullptr, uint32_t ldx = 0,
              uint32_t ldy = 0) const;
  uint32_t in() const { return in_; }
  uint32_t out() const { return out_; }
  double flops(uint32_t rows) const { return 2.0 * rows * in_ * out_; }

 private:
  const Gemm& gemm_;
  uint32_t in_, out_;
  engine::Buffer weight_t_;
  engine::Buffer bias_;
  bool has_bias_;
};

// CPU reference (double accumulation) with the same indexing as the kernel. bias may be null; if
// residual is non-null it is indexed like C.
struct HostMatrix {
  const float* data;
  uint32_t offset, ld;
  uint32_t batch_stride[3];
};
void gemm_ref(const GemmShape& shape, const HostMatrix& a, const HostMatrix& b, float* c, uint32_t c_offset,
              uint32_t ldc, const uint32_t c_batch_stride[3], const float* bias, const float* residual,
              const Epilogue& epilogue);

float activate_ref(float v, const Epilogue& e);

}  // namespace kernels
