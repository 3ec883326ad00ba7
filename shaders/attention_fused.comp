// SPDX-License-Identifier: MIT
// Multi-head attention in one pass: out = softmax(scale * Q K^T + mask) V for one head of one
// sequence per subgroup row block, without writing the scores anywhere (the three-dispatch path,
// kernels/attention.cpp, writes and reads them twice through memory).
//
// A subgroup of SGS lanes owns TM query rows. Keys come in blocks of KPL*SGS, each lane holding the
// scores of KPL keys for all TM rows (the layout of gemm.comp's [N, K] variant: Q texels shared with
// subgroupShuffle, the lane's own KPL key rows fetched). The block's softmax is online (running row
// max and sum, earlier output rescaled when the max grows), so any key length works with registers
// of one block. For the value product each lane owns CPL head channels per column group (DG groups
// of CPL*SGS channels); the probabilities go round the subgroup, KPL keys at a time.
//
// KPL and CPL are 4, or 2 for short sequences and narrow heads (kernels/attention.cpp picks them):
// the generator's self-attention has 32 keys of 32 channels a head, which at 16 lanes and 4 of each
// a lane would score 64 keys and multiply-add 64 channels, the half past the end thrown away.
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
#ifndef KPL
#define KPL 4  // keys a lane scores in a block
#endif
#ifndef CPL
#define CPL 4  // head channels a lane owns in a column group
#endif
#if TM % 4 != 0
#error "TM must be a multiple of 4"
#endif
#if KPL == 4
#define KVEC vec4
#elif KPL == 2
#define KVEC vec2
#else
#error "KPL must be 2 or 4"
#endif
#if CPL == 4
#define CVEC vec4
#elif CPL == 2
#define CVEC vec2
#else
#error "CPL must be 2 or 4"
#endif
#define AF ((TM + SGS - 1) / SGS)  // query texels each lane fetches per channel quad
#define ATTN_HAS_MASK 1u

layout(binding = 0) uniform samplerBuffer q_tex;
layout(binding = 1) uniform samplerBuffer k_tex;
layout(binding = 2) uniform samplerBuffer v_tex;
layout(binding = 3) uniform samplerBuffer mask_tex;  // [batch, mask_ld]
layout(binding = 4) writeonly buffer Out { CVEC out_v[]; };  // CPL floats an element

// A sequence view: element (b, n, h, t, d) at off + b*s0 + n*s1 + h*head_dim + t*ld + d (floats,
// all multiples of 4). b: batch entry, n: inner sequence (MAED's tokens), h: head.
struct View {
  uint off, ld, s0, s1;
};

layout(push_constant) uniform Push {  // kernels::AttentionPush
  uint q_len, kv_len, head_dim;
  uint inner, heads;  // sequence z = (b * inner + n) * heads + h
  uint mask_ld;
  float scale;
  uint flags;         // ATTN_HAS_MASK
  uint sequences;     // batch * inner * heads
  View q, k, v, o;
} pc;

#define NEG_INF uintBitsToFloat(0xff800000u)

float max_of(vec4 v) { return max(max(v.x, v.y), max(v.z, v.w)); }
float max_of(vec2 v) { return max(v.x, v.y); }
float sum_of(vec4 v) { return (v.x + v.y) + (v.z + v.w); }
float sum_of(vec2 v) { return v.x + v.y; }
// The lane's CPL channels of a texel holding 4 (`upper`: the second pair, where CPL is 2).
CVEC channels_of(vec4 t, bool upper) {
#if CPL == 4
  return t;
#else
  return upper ? t.zw : t.xy;
#endif
}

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
  // A subgroup's task is one block of TM query rows of one sequence, the tasks numbered row block first
  // over a grid of (x, y) workgroups of WM subgroups each: so that a workgroup's subgroups share the
  // work of sequences shorter than its WM * TM rows (the generator's 32 frames: one subgroup each), not
  // one sequence a workgroup with the rest of its subgroups idle.
  const uint row_blocks = (Lq + TM - 1u) / TM;
  const uint task = (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * WM + sg;
  const uint z = task / row_blocks, m0 = (task - z * row_blocks) * TM;
  if (z >= pc.sequences) return;  // whole subgroups leave together: the shuffles need every lane

  const uint heads = pc.heads, inner = pc.inner;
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
  // This lane's head channels in each column group (clamped; the store skips the ones past dh), and
  // where CPL is 2 which pair of their texel they are.
  uint d_at[DG];
  [[unroll]] for (uint g = 0u; g < DG; ++g) d_at[g] = min(g * uint(CPL) * SGS + uint(CPL) * lane, dh - uint(CPL));
  bool upper[DG];
  [[unroll]] for (uint g = 0u; g < DG; ++g) upper[g] = (d_at[g] & 2u) != 0u;

  CVEC o[DG * TM];
  [[unroll]] for (uint i = 0u; i < DG * TM; ++i) o[i] = CVEC(0.0);
  // Per four rows: the running max of their scores (the same in every lane), and this lane's share
  // of their running sums of exp(score - max).
  vec4 row_max[TM / 4u], part[TM / 4u];
  [[unroll]] for (uint i4 = 0u; i4 < TM / 4u; ++i4) {
    row_max[i4] = vec4(NEG_INF);
    part[i4] = vec4(0.0);
  }

  for (uint kb = 0u; kb < Lk; kb += uint(KPL) * SGS) {
    // --- scores of this lane's KPL keys for every row
    const uint j0 = kb + uint(KPL) * lane;
    int k_at[KPL];
    [[unroll]] for (uint t = 0u; t < uint(KPL); ++t) k_at[t] = int((k_base + min(j0 + t, Lk - 1u) * k_ld) >> 2);
    KVEC s[TM];
    [[unroll]] for (uint i = 0u; i < TM; ++i) s[i] = KVEC(0.0);
    for (int dq = 0; dq < quads_d; ++dq) {
      vec4 qv[AF];
      [[unroll]] for (uint r = 0u; r < AF; ++r) qv[r] = texelFetch(q_tex, q_row[r] + dq);
      const vec4 k0 = texelFetch(k_tex, k_at[0] + dq), k1 = texelFetch(k_tex, k_at[1] + dq);
#if KPL == 4
      const vec4 k2 = texelFetch(k_tex, k_at[2] + dq), k3 = texelFetch(k_tex, k_at[3] + dq);
#endif
      [[unroll]] for (uint i = 0u; i < TM; ++i) {
        const vec4 a = subgroupShuffle(qv[i / SGS], i % SGS);
#if KPL == 4
        s[i] += vec4(dot(a, k0), dot(a, k1), dot(a, k2), dot(a, k3));
#else
        s[i] += vec2(dot(a, k0), dot(a, k1));
#endif
      }
    }
    // Keys past the end and masked keys take no part (a select: their scores may be anything). The
    // mask's texel holds the 4 keys from `quad`; where KPL is 2 the lane's pair is one half of it.
    const uint quad = j0 & ~3u;
    bvec4 keep4 = lessThan(uvec4(quad) + uvec4(0u, 1u, 2u, 3u), uvec4(Lk));
    if (masked) {
      const bvec4 open = lessThanEqual(texelFetch(mask_tex, mask_base + int(min(quad, (Lk - 1u) & ~3u) >> 2)), vec4(0.5));
      keep4 = notEqual(uvec4(keep4) & uvec4(open), uvec4(0u));
    }
#if KPL == 4
    const bvec4 keep = keep4;
#else
    const bvec2 keep = (j0 & 2u) != 0u ? keep4.zw : keep4.xy;
#endif
    [[unroll]] for (uint i = 0u; i < TM; ++i) s[i] = mix(KVEC(NEG_INF), s[i] * scale, keep);

    // --- online softmax, four rows a vec4: the new row maxima (one butterfly), the block's
    // probabilities, and the rescaling of what came before. Written out component by component:
    // a loop or a condition here leaves the arrays indexed at run time, which lavapipe moves to
    // memory for the whole shader (4x slower, measured).
    [[unroll]] for (uint i4 = 0u; i4 < TM / 4u; ++i4) {
      const uint r = 4u * i4;
      const vec4 m_new = max(row_max[i4], subgroup_max(vec4(max_of(s[r]), max_of(s[r + 1u]), max_of(s[r + 2u]), max_of(s[r + 3u]))));
      // While every key so far is masked the max is -inf: subtract 0 instead (exp(-inf) = 0).
      const vec4 m_sub = mix(m_new, vec4(0.0), equal(m_new, vec4(NEG_INF)));
      const vec4 corr = exp(row_max[i4] - m_sub);
      s[r] = exp(s[r] - m_sub.x);
      s[r + 1u] = exp(s[r + 1u] - m_sub.y);
      s[r + 2u] = exp(s[r + 2u] - m_sub.z);
      s[r + 3u] = exp(s[r + 3u] - m_sub.w);
      part[i4] = part[i4] * corr + vec4(sum_of(s[r]), sum_of(s[r + 1u]), sum_of(s[r + 2u]), sum_of(s[r + 3u]));
      [[unroll]] for (uint g = 0u; g < DG; ++g) {
        o[g * TM + r] *= corr.x;
        o[g * TM + r + 1u] *= corr.y;
        o[g * TM + r + 2u] *= corr.z;
        o[g * TM + r + 3u] *= corr.w;
      }
      row_max[i4] = m_new;
    }

    // --- out += P V over this block's keys. Lane l starts with its own KPL keys and passes its
    // probabilities on to lane l - 1 each step, so at step t it holds the keys of lane (l + t) % SGS
    // and fetches those KPL value rows itself. A shuffle from a lane chosen by the loop counter would be a
    // runtime lane index, which lavapipe turns into a per-lane loop (8x slower, measured); a fixed
    // rotation is a constant permutation.
    const uint next = (lane + 1u) & (SGS - 1u);
    for (uint t = 0u; t < SGS; ++t) {
      const uint j = kb + uint(KPL) * ((lane + t) & (SGS - 1u));
      int v_row[KPL];
      [[unroll]] for (uint c = 0u; c < uint(KPL); ++c) v_row[c] = int(v_base + min(j + c, Lk - 1u) * v_ld);
      [[unroll]] for (uint g = 0u; g < DG; ++g) {
        const CVEC v0 = channels_of(texelFetch(v_tex, (v_row[0] + int(d_at[g])) >> 2), upper[g]);
        const CVEC v1 = channels_of(texelFetch(v_tex, (v_row[1] + int(d_at[g])) >> 2), upper[g]);
#if KPL == 4
        const CVEC v2 = channels_of(texelFetch(v_tex, (v_row[2] + int(d_at[g])) >> 2), upper[g]);
        const CVEC v3 = channels_of(texelFetch(v_tex, (v_row[3] + int(d_at[g])) >> 2), upper[g]);
        [[unroll]] for (uint i = 0u; i < TM; ++i) o[g * TM + i] += s[i].x * v0 + s[i].y * v1 + s[i].z * v2 + s[i].w * v3;
#else
        [[unroll]] for (uint i = 0u; i < TM; ++i) o[g * TM + i] += s[i].x * v0 + s[i].y * v1;
#endif
      }
      [[unroll]] for (uint i = 0u; i < TM; ++i) s[i] = subgroupShuffle(s[i], next);
    }
  }

  // --- normalise by the row sums (0 when every key is masked: 0 * inf = NaN, as PyTorch) and store
  vec4 inv[TM / 4u];
  [[unroll]] for (uint i4 = 0u; i4 < TM / 4u; ++i4) inv[i4] = 1.0 / subgroup_sum(part[i4]);
  [[unroll]] for (uint g = 0u; g < DG; ++g) {
    const uint d = g * uint(CPL) * SGS + uint(CPL) * lane;
    if (d < dh) {
      [[unroll]] for (uint i = 0u; i < TM; ++i) {
        if (m0 + i < Lq) out_v[(o_base + (m0 + i) * o_ld + d) / uint(CPL)] = o[g * TM + i] * inv[i / 4u][i % 4u];
      }
    }
  }
}
