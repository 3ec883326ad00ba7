// SPDX-License-Identifier: MIT
#pragma once
#include <cstdint>

#include "engine/device.h"
#include "engine/stream.h"

namespace kernels {

enum class NormMode : uint32_t { affine = 0, plain = 1, adain = 2, rms = 3 };  // see shaders/layernorm.comp

struct LayerNormPush {  // mirrors `Push` in shaders/layernorm.comp
  uint32_t rows, C, ldx, ldo, mode, has_res;
  float eps;
  uint32_t rows_per_sample, gamma_off, beta_off, mod_ld, residual_repeat;
};
static_assert(sizeof(LayerNormPush) == 48, "push block layout");

struct LayerNormArgs {
  uint32_t rows = 0, C = 0;          // C a multiple of 4
  engine::Binding x, out;            // may be the same range
  uint32_t ldx = 0, ldo = 0;         // default C
  const engine::Binding* residual = nullptr;  // added to x first; rows of stride ldx
  uint32_t residual_repeat = 1;      // rows of x per residual row (T: one row a sample, added to each of its T tokens)
  NormMode mode = NormMode::affine;
  float eps = 1e-5f;
  // affine: gamma and beta [C]; adain: gamma and beta rows of the per-sample modulation, e.g. both
  // in the [S, 2C] output of Linear(w_dim -> 2C): gamma at offset 0, beta at offset C, mod_ld 2C.
  const engine::Binding* gamma = nullptr;
  const engine::Binding* beta = nullptr;
  uint32_t gamma_off = 0, beta_off = 0, mod_ld = 0;
  uint32_t rows_per_sample = 1;      // adain: tokens per sample
};

// Per-token LayerNorm / AdaIN / RMS normalisation, one subgroup per row.
class LayerNorm {
 public:
  explicit LayerNorm(engine::Device& device);
  void record(engine::Stream& s, const LayerNormArgs& a) const;
  static double bytes(const LayerNormArgs& a) {
    return (2.0 + (a.residual ? 1.0 / a.residual_repeat : 0.0)) * 4.0 * a.rows * a.C;
  }

 private:
  engine::Device& device_;
};

// Reference in double; host pointers with the same layout as the device bindings.
void layernorm_ref(const LayerNormArgs& a, const float* x, const float* residual, const float* gamma, const float* beta,
                   float* out);

}  // namespace kernels
