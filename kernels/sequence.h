// SPDX-License-Identifier: MIT
// The small sequence ops around the transformers: positional encodings, reparameterisation, masked
// mean over time, and strided row copies (concatenation along time, broadcast tokens, transposes).
// Every channel count, offset and stride is in floats and a multiple of 4.
#pragma once
#include <cstdint>
#include <vector>

#include "engine/device.h"
#include "engine/stream.h"

namespace kernels {

// ACTOR's sinusoidal table, in double then rounded: pe[p, 2i] = sin(p * exp(-2i ln(10000) / C)),
// pe[p, 2i+1] = cos(same); shape [length, C].
std::vector<float> positional_encoding_table(uint32_t length, uint32_t C);

struct AddBroadcastPush {
  uint32_t quads, period_quads, y_off_quads;
};
// out[i] = x[i] + y[y_off + i % period] over n floats, e.g. x [B, T, C] + pe[T, C] (period T*C).
class AddBroadcast {
 public:
  explicit AddBroadcast(engine::Device& device);
  void record(engine::Stream& s, const engine::Binding& x, const engine::Binding& y, const engine::Binding& out,
              uint32_t n, uint32_t period, uint32_t y_off = 0) const;

 private:
  engine::Device& device_;
  const engine::Pipeline& pipeline_;
};
void add_broadcast_ref(const float* x, const float* y, float* out, uint32_t n, uint32_t period, uint32_t y_off);

struct ReparameterizePush {
  uint32_t B, C, mu_off, mu_ld, lv_off, lv_ld;
};
// z[b, c] = mu[mu_off + b*mu_ld + c] + exp(logvar[lv_off + b*lv_ld + c] / 2) * eps[b*C + c].
class Reparameterize {
 public:
  explicit Reparameterize(engine::Device& device);
  void record(engine::Stream& s, const engine::Binding& mu, const engine::Binding& logvar, const engine::Binding& eps,
              const engine::Binding& z, const ReparameterizePush& shape) const;

 private:
  engine::Device& device_;
  const engine::Pipeline& pipeline_;
};
void reparameterize_ref(const float* mu, const float* logvar, const float* eps, float* z, const ReparameterizePush& p);

struct MaskedMeanPush {
  uint32_t B, T, C, sb, st;
};
// out[b, c] = mean over valid t (mask[b*T + t] > 0.5) of x[b*sb + t*st + c]; NaN if none is valid.
class MaskedMean {
 public:
  explicit MaskedMean(engine::Device& device);
  void record(engine::Stream& s, const engine::Binding& x, const engine::Binding& mask, const engine::Binding& out,
              const MaskedMeanPush& shape) const;

 private:
  engine::Device& device_;
  const engine::Pipeline& pipeline_;
};
void masked_mean_ref(const float* x, const float* mask, float* out, const MaskedMeanPush& p);

struct CopyRowsPush {
  uint32_t B, T, C;
  uint32_t src_off, ssb, sst;
  uint32_t dst_off, dsb, dst;
};
// dst[dst_off + b*dsb + t*dst + c] = src[src_off + b*ssb + t*sst + c].
class CopyRows {
 public:
  explicit CopyRows(engine::Device& device);
  void record(engine::Stream& s, const engine::Binding& src, const engine::Binding& dst, const CopyRowsPush& p) const;

 private:
  engine::Device& device_;
  const engine::Pipeline& pipeline_;
};
void copy_rows_ref(const float* src, float* dst, const CopyRowsPush& p);

struct GateMixPush {
  uint32_t frames, tokens, cq, ldg_quads;
};
// MAED's parallel spatial/temporal mix: out = xs * a0 + xt * a1 with (a0, a1) the softmax of the
// interleaved gate logits g[f, 2c], g[f, 2c + 1]. xs, xt, out [F, N, C]; g rows of stride ldg >= 2C.
class GateMix {
 public:
  explicit GateMix(engine::Device& device);
  void record(engine::Stream& s, const engine::Binding& xs, const engine::Binding& xt, const engine::Binding& g,
              const engine::Binding& out, uint32_t frames, uint32_t tokens, uint32_t C, uint32_t ldg) const;

 private:
  engine::Device& device_;
  const engine::Pipeline& pipeline_;
};
void gate_mix_ref(const float* xs, const float* xt, const float* g, float* out, uint32_t frames, uint32_t tokens,
                  uint32_t C, uint32_t ldg);

}  // namespace kernels
