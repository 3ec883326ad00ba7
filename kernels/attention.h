// SPDX-License-Identifier: MIT
// Multi-head scaled dot-product attention, softmax(Q K^T / sqrt(d_h) + mask) V, as three dispatches:
// batched GEMM (scores), masked row softmax, batched GEMM (weighted values).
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
  engine::Binding scores;  // scratch of scores_floats() floats
  float scale = 0.f;       // 0: 1/sqrt(head_dim)
};

class Attention {
 public:
  Attention(engine::Device& device, const Gemm& gemm);
  // Records the three stages with the barriers between them; the caller orders the output's uses.
  void record(engine::Stream& s, const AttentionArgs& a) const;
  static uint64_t scores_floats(const AttentionArgs& a) {
    return uint64_t(a.batch) * a.inner * a.heads * a.q_len * round_up4(a.kv_len);
  }
  static double flops(const AttentionArgs& a) {
    return 4.0 * a.batch * a.inner * a.heads * a.q_len * a.kv_len * a.head_dim;
  }

 private:
  const Gemm& gemm_;
  Softmax softmax_;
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
