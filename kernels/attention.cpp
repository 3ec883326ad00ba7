// SPDX-License-Identifier: MIT
#include "kernels/attention.h"

#include <cmath>

#include "engine/error.h"

namespace kernels {

Attention::Attention(engine::Device& device, const Gemm& gemm) : gemm_(gemm), softmax_(device) {}

void Attention::record(engine::Stream& s, const AttentionArgs& a) const {
  if (!a.batch || !a.heads || !a.q_len || !a.kv_len || !a.head_dim) VMP_FAIL("attention: empty shape");
  if (a.head_dim % 4) VMP_FAIL("attention: head_dim must be a multiple of 4");
  if (a.scores.range < scores_floats(a) * 4) VMP_FAIL("attention: scores scratch is too small");
  auto stride = [](const SequenceView& v, uint32_t len) { return v.batch_stride ? v.batch_stride : len * v.ld; };
  const uint32_t lds = round_up4(a.kv_len);
  const float scale = a.scale != 0.f ? a.scale : 1.f / std::sqrt(float(a.head_dim));

  // scores[b, h, i, j] = scale * q_i . k_j
  GemmShape qk;
  qk.M = a.q_len;
  qk.N = a.kv_len;
  qk.K = a.head_dim;
  if (a.inner == 0) VMP_FAIL("attention: inner must be at least 1");
  qk.batch[0] = a.batch;
  qk.batch[1] = a.inner;
  qk.batch[2] = a.heads;
  const uint32_t per_inner = a.heads * a.q_len * lds;
  MatrixView qv{a.q.binding, a.q.offset, a.q.ld, {stride(a.q, a.q_len), a.q.inner_stride, a.head_dim}};
  MatrixView kv{a.k.binding, a.k.offset, a.k.ld, {stride(a.k, a.kv_len), a.k.inner_stride, a.head_dim}};
  MatrixView sv{a.scores, 0, lds, {a.inner * per_inner, per_inner, a.q_len * lds}};
  Epilogue ep;
  ep.alpha = scale;
  gemm_.record(s, qk, qv, kv, sv, nullptr, nullptr, ep);
  s.barrier();

  softmax_.record(s, a.scores, a.scores, a.batch * a.inner * a.heads * a.q_len, a.kv_len, lds, 1.f,
                  a.key_padding_mask, a.inner * a.heads * a.q_len, a.mask_ld);
  s.barrier();

  // out[b, i, h*dh + d] = sum_j p[b, h, i, j] v[b, j, h*dh + d]
  GemmShape pv;
  pv.M = a.q_len;
  pv.N = a.head_dim;
  pv.K = a.kv_len;
  pv.batch[0] = a.batch;
  pv.batch[1] = a.inner;
  pv.batch[2] = a.heads;
  pv.b_is_kn = true;
  MatrixView vv{a.v.binding, a.v.offset, a.v.ld, {stride(a.v, a.kv_len), a.v.inner_stride, a.head_dim}};
  MatrixView ov{a.out.binding, a.out.offset, a.out.ld, {stride(a.out, a.q_len), a.out.inner_stride, a.head_dim}};
  gemm_.record(s, pv, sv, vv, ov);
}

}  // namespace kernels
