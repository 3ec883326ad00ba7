// SPDX-License-Identifier: MIT
// Multi-head scaled dot-product attention, softmax(Q K^T / sqrt(d_h) + mask) V. Two paths:
// - fused (shaders/attention_fused.comp): scores, mask, softmax and the value product in one
//   dispatch, the scores never leaving registers; where the subgroup GEMM core runs and head_dim
//   fits its column groups;
// - unfused, anywhere: batched GEMM (scores into a scratch), masked row softmax, batched GEMM.
#pragma once
#include <cstdint>

#include "kernels/gemm.h"
#include "kernels/softmax.h"

namespace kernels {

// Rows of one sequence inside a buffer: token t of batch b, head h, channel d is at float index
// offset + b*batch_stride + t*ld + h*head_dim + d. This covers PyTorch's packed in_proj output
// [B, L, 3C] (q at offset 0, k at C, v at 2C, ld = 3C) and plain [B, L, C] tensors.
struct SequenceView {
  engine::Binding binding;
  uint32_t offset = 0;
  uint32_t ld = 0;
  uint32_t batch_stride = 0;  // 0: length * ld
  uint32_t inner_stride = 0;  // between the `inner` sequences of one batch entry (AttentionArgs::inner)
};

struct AttentionArgs {
  uint32_t batch = 1, heads = 1, q_len = 1, kv_len = 1, head_dim = 1;
  // Independent sequences per batch entry, `inner_stride` floats apart: MAED's temporal attention
  // runs over the frames of every token n of a clip (rows N*3C apart, sequences 3C apart).
  uint32_t inner = 1;
  SequenceView q, k, v, out;
  const engine::Binding* key_padding_mask = nullptr;  // [batch, mask_ld]; > 0.5 = ignore that key
  uint32_t mask_ld = 0;
  engine::Binding scores;  // scratch of scratch_floats() floats (none on the fused path)
  float scale = 0.f;       // 0: 1/sqrt(head_dim)
};

struct AttentionPush {  // mirrors `Push` in shaders/attention_fused.comp
  uint32_t q_len, kv_len, head_dim, inner, heads, mask_ld;
  float scale;
  uint32_t flags;
  uint32_t sequences;  // batch * inner * heads
  struct View {
    uint32_t off, ld, s0, s1;
  } q, k, v, o;
};
static_assert(sizeof(AttentionPush) == 100, "push block layout");

class Attention {
 public:
  enum class Path { automatic, fused, unfused };
  // automatic: fused wherever it runs (fused()), else unfused. fused fails where it cannot run.
  Attention(engine::Device& device, const Gemm& gemm, Path path = Path::automatic);
  // Records the stages with the barriers between them; the caller orders the output's uses.
  void record(engine::Stream& s, const AttentionArgs& a) const;
  // Whether this launcher takes the fused path for these arguments.
  bool fused(const AttentionArgs& a) const;
  // The scores scratch record() needs: 0 on the fused path.
  uint64_t scratch_floats(const AttentionArgs& a) const { return fused(a) ? 0 : scores_floats(a); }
  static uint64_t scores_floats(const AttentionArgs& a) {
    return uint64_t(a.batch) * a.inner * a.heads * a.q_len * round_up4(a.kv_len);
  }
  static double flops(const AttentionArgs& a) {
    return 4.0 * a.batch * a.inner * a.heads * a.q_len * a.kv_len * a.head_dim;
  }

 private:
  void record_fused(engine::Stream& s, const AttentionArgs& a, float scale) const;
  void record_unfused(engine::Stream& s, const AttentionArgs& a, float scale) const;

  engine::Device& device_;
  const Gemm& gemm_;
  Softmax softmax_;
  Path path_;
  uint32_t sgs_ = 0;  // subgroup size the fused shader is built for; 0: no fused path here
};

// Reference in double, same layouts (inner = 1).
struct HostSequence {
  const float* data;
  uint32_t offset, ld, batch_stride;
};
void attention_ref(uint32_t batch, uint32_t heads, uint32_t q_len, uint32_t kv_len, uint32_t head_dim,
                   const HostSequence& q, const HostSequence& k, const HostSequence& v, float* out,
                   uint32_t out_offset, uint32_t out_ld, uint32_t out_batch_stride, const float* mask,
                   uint32_t mask_ld, float scale);

}  // namespace kernels
