// SPDX-License-Identifier: MIT
// Multi-head attention in one pass: out = softmax(scale * Q K^T + mask) V for one head of one
// sequence per subgroup row block, without writing the scores anywhere (the three-dispatch path,
// kernels/attention.cpp, writes and reads them twice through memory).
//
// A subgroup of SGS lanes owns TM query rows. Keys come in blocks of 4*SGS, each lane holding the
// scores of 4 keys for all TM rows (the layout of gemm.comp's [N, K] variant: Q texels shared with
// subgroupShuffle, the lane's own 4 key rows fetched). The block's softmax is online (running row
// max and sum, earlier output rescaled when the max grows), so any key length works with registers
// of one block. For the value product each lane owns 4 head channels per column group (DG groups of
// 4*SGS channels); the probabilities go round the subgroup, 4 keys at a time.
//
// Semantics as the reference (kernels::attention_ref) and PyTorch: keys the key-padding mask marks
// (> 0.5) are ignored; a row with every key masked comes out NaN; a NaN score poisons its row.
#version 450
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle : require
#include "common.glsl"

#ifndef SGS
#define SGS 16
#endif
#ifndef TM
#define TM 16
#endif
#ifndef DG
#define DG 1  // column groups: head_dim <= DG * 4 * SGS
#endif
#if TM % 4 != 0
#error "TM must be a multiple of 4"
#endif
#define AF ((TM + SGS - 1) / SGS)  // query texels each lane fetches per channel quad
#define ATTN_HAS_MASK 1u

layout(binding = 0) uniform samplerBuffer q_tex;
layout(binding = 1) uniform samplerBuffer k_tex;
layout(binding = 2) uniform samplerBuffer v_tex;
layout(binding = 3) uniform samplerBuffer mask_tex;  // [batch, mask_ld]
layout(binding = 4) writeonly buffer Out { vec4 out_v[]; };

// A sequence view: element (b, n, h, t, d) at off + b*s0 + n*s1 + h*head_dim + t*ld + d (floats,
// all multiples of 4). b: batch entry, n: inner sequence (MAED's tokens), h: head.
struct View {
  uint off, ld, s0, s1;
};

layout(push_constant) uniform Push {  // kernels::AttentionPush
  uint q_len, kv_len, head_dim;
  uint inner, heads;  // workgroup z = (b * inner + n) * heads + h
  uint mask_ld;
  float scale;
  uint flags;         // ATTN_HAS_MASK
  View q, k, v, o;
} pc;

#define NEG_INF uintBitsToFloat(0xff800000u)

float max4(vec4 v) { return max(max(v.x, v.y), max(v.z, v.w)); }
float sum4(vec4 v) { return (v.x + v.y) + (v.z + v.w); }

// Butterfly all-reduce over the subgroup (docs/LAVAPIPE.md §7.6): every lane ends with the result.
// Written out, not looped over w <<= 1: NIR cannot count that loop's trips, so it stays a loop and
// the xor masks become run-time lane indices (a per-lane loop on lavapipe: 4x slower, measured).
#define VMP_BUTTERFLY(v, OP) \
  v = OP(v, subgroupShuffleXor(v, 1u)); \
  v = OP(v, subgroupShuffleXor(v, 2u)); \
  if (SGS > 4u) v = OP(v, subgroupShuffleXor(v, 4u)); \
  if (SGS > 8u) v = OP(v, subgroupShuffleXor(v, 8u)); \
  if (SGS > 16u) v = OP(v, subgroupShuffleXor(v, 16u));
vec4 add_op(vec4 a, vec4 b) { return a + b; }
vec4 subgroup_max(vec4 v) {
  VMP_BUTTERFLY(v, max)
  return v;
}
vec4 subgroup_sum(vec4 v) {
  VMP_BUTTERFLY(v, add_op)
  return v;
}

void main() {
  // Push constants once into locals: every push-constant read is a per-lane gather on lavapipe.
  const uint Lq = pc.q_len, Lk = pc.kv_len, dh = pc.head_dim;
  if (Lq == 0u || Lk == 0u || dh == 0u) return;  // the all-zero warm-up dispatch
  const uint WM = gl_WorkGroupSize.x / SGS;
  const uint sg = gl_SubgroupID, lane = gl_SubgroupInvocationID;
  const uint m0 = (gl_WorkGroupID.x * WM + sg) * TM;
  if (m0 >= Lq) return;  // whole subgroups leave together: the shuffles need every lane

  const uint z = gl_WorkGroupID.z, heads = pc.heads, inner = pc.inner;
  const uint h = z % heads, n = (z / heads) % inner, b = z / (heads * inner);
  const uint q_base = pc.q.off + b * pc.q.s0 + n * pc.q.s1 + h * dh, q_ld = pc.q.ld;
  const uint k_base = pc.k.off + b * pc.k.s0 + n * pc.k.s1 + h * dh, k_ld = pc.k.ld;
  const uint v_base = pc.v.off + b * pc.v.s0 + n * pc.v.s1 + h * dh, v_ld = pc.v.ld;
  const uint o_base = pc.o.off + b * pc.o.s0 + n * pc.o.s1 + h * dh, o_ld = pc.o.ld;
  const float scale = pc.scale;
  const bool masked = vmp_flags(pc.flags) != 0u;
  const int mask_base = int((b * pc.mask_ld) >> 2);
  const int quads_d = int(dh >> 2);

  // The query rows this lane fetches for the others (row m0 + lane + r*SGS, clamped).
  int q_row[AF];
  [[unroll]] for (uint r = 0u; r < AF; ++r) q_row[r] = int((q_base + min(m0 + lane + r * SGS, Lq - 1u) * q_ld) >> 2);
  // This lane's head channels in each column group (clamped; the store skips the ones past dh).
  uint d_at[DG];
  [[unroll]] for (uint g = 0u; g < DG; ++g) d_at[g] = min(g * 4u * SGS + 4u * lane, dh - 4u);

  vec4 o[DG * TM];
  [[unroll]] for (uint i = 0u; i < DG * TM; ++i) o[i] = vec4(0.0);
  // Per four rows: the running max of their scores (the same in every lane), and this lane's share
  // of their running sums of exp(score - max).
  vec4 row_max[TM / 4u], part[TM / 4u];
  [[unroll]] for (uint i4 = 0u; i4 < TM / 4u; ++i4) {
    row_max[i4] = vec4(NEG_INF);
    part[i4] = vec4(0.0);
  }

  for (uint kb = 0u; kb < Lk; kb += 4u * SGS) {
    // --- scores of this lane's 4 keys for every row
    const uint j0 = kb + 4u * lane;
    int k_at[4];
    [[unroll]] for (uint t = 0u; t < 4u; ++t) k_at[t] = int((k_base + min(j0 + t, Lk - 1u) * k_ld) >> 2);
    vec4 s[TM];
    [[unroll]] for (uint i = 0u; i < TM; ++i) s[i] = vec4(0.0);
    for (int dq = 0; dq < quads_d; ++dq) {
      vec4 qv[AF];
      [[unroll]] for (uint r = 0u; r < AF; ++r) qv[r] = texelFetch(q_tex, q_row[r] + dq);
      const vec4 k0 = texelFetch(k_tex, k_at[0] + dq), k1 = texelFetch(k_tex, k_at[1] + dq);
      const vec4 k2 = texelFetch(k_tex, k_at[2] + dq), k3 = texelFetch(k_tex, k_at[3] + dq);
      [[unroll]] for (uint i = 0u; i < TM; ++i) {
        const vec4 a = subgroupShuffle(qv[i / SGS], i % SGS);
        s[i] += vec4(dot(a, k0), dot(a, k1), dot(a, k2), dot(a, k3));
      }
    }
    // Keys past the end and masked keys take no part (a select: their scores may be anything).
    bvec4 keep = lessThan(uvec4(j0) + uvec4(0u, 1u, 2u, 3u), uvec4(Lk));
    if (masked) {
      const bvec4 open = lessThanEqual(texelFetch(mask_tex, mask_base + int(min(j0, (Lk - 1u) & ~3u) >> 2)), vec4(0.5));
      keep = notEqual(uvec4(keep) & uvec4(open), uvec4(0u));
    }
    [[unroll]] for (uint i = 0u; i < TM; ++i) s[i] = mix(vec4(NEG_INF), s[i] * scale, keep);

    // --- online softmax, four rows a vec4: the new row maxima (one butterfly), the block's
    // probabilities, and the rescaling of what came before. Written out component by component:
    // a loop or a condition here leaves the arrays indexed at run time, which lavapipe moves to
    // memory for the whole shader (4x slower, measured).
    [[unroll]] for (uint i4 = 0u; i4 < TM / 4u; ++i4) {
      const uint r = 4u * i4;
      const vec4 m_new = max(row_max[i4], subgroup_max(vec4(max4(s[r]), max4(s[r + 1u]), max4(s[r + 2u]), max4(s[r + 3u]))));
      // While every key so far is masked the max is -inf: subtract 0 instead (exp(-inf) = 0).
      const vec4 m_sub = mix(m_new, vec4(0.0), equal(m_new, vec4(NEG_INF)));
      const vec4 corr = exp(row_max[i4] - m_sub);
      s[r] = exp(s[r] - m_sub.x);
      s[r + 1u] = exp(s[r + 1u] - m_sub.y);
      s[r + 2u] = exp(s[r + 2u] - m_sub.z);
      s[r + 3u] = exp(s[r + 3u] - m_sub.w);
      part[i4] = part[i4] * corr + vec4(sum4(s[r]), sum4(s[r + 1u]), sum4(s[r + 2u]), sum4(s[r + 3u]));
      [[unroll]] for (uint g = 0u; g < DG; ++g) {
        o[g * TM + r] *= corr.x;
        o[g * TM + r + 1u] *= corr.y;
        o[g * TM + r + 2u] *= corr.z;
        o[g * TM + r + 3u] *= corr.w;
      }
      row_max[i4] = m_new;
    }

    // --- out += P V over this block's keys. Lane l starts with its own 4 keys and passes its
    // probabilities on to lane l - 1 each step, so at step t it holds key quad (l + t) % SGS and
    // fetches those 4 value rows itself. A shuffle from a lane chosen by the loop counter would be a
    // runtime lane index, which lavapipe turns into a per-lane loop (8x slower, measured); a fixed
    // rotation is a constant permutation.
    const uint next = (lane + 1u) & (SGS - 1u);
    for (uint t = 0u; t < SGS; ++t) {
      const uint j = kb + 4u * ((lane + t) & (SGS - 1u));
      int v_row[4];
      [[unroll]] for (uint c = 0u; c < 4u; ++c) v_row[c] = int(v_base + min(j + c, Lk - 1u) * v_ld);
      [[unroll]] for (uint g = 0u; g < DG; ++g) {
        const vec4 v0 = texelFetch(v_tex, (v_row[0] + int(d_at[g])) >> 2);
        const vec4 v1 = texelFetch(v_tex, (v_row[1] + int(d_at[g])) >> 2);
        const vec4 v2 = texelFetch(v_tex, (v_row[2] + int(d_at[g])) >> 2);
        const vec4 v3 = texelFetch(v_tex, (v_row[3] + int(d_at[g])) >> 2);
        [[unroll]] for (uint i = 0u; i < TM; ++i) o[g * TM + i] += s[i].x * v0 + s[i].y * v1 + s[i].z * v2 + s[i].w * v3;
      }
      [[unroll]] for (uint i = 0u; i < TM; ++i) s[i] = subgroupShuffle(s[i], next);
    }
  }

  // --- normalise by the row sums (0 when every key is masked: 0 * inf = NaN, as PyTorch) and store
  vec4 inv[TM / 4u];
  [[unroll]] for (uint i4 = 0u; i4 < TM / 4u; ++i4) inv[i4] = 1.0 / subgroup_sum(part[i4]);
  [[unroll]] for (uint g = 0u; g < DG; ++g) {
    const uint d = g * 4u * SGS + 4u * lane;
    if (d < dh) {
      [[unroll]] for (uint i = 0u; i < TM; ++i) {
        if (m0 + i < Lq) out_v[(o_base + (m0 + i) * o_ld + d) >> 2] = o[g * TM + i] * inv[i / 4u][i % 4u];
      }
    }
  }
}
