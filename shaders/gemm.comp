// SPDX-License-Identifier: MIT
// Batched GEMM with a fused epilogue:  C = act(alpha * A . op(B) + bias) + R
//   A [M, K] rows of stride lda; B either [N, K] (B_KN = 0: a PyTorch Linear weight, C = A W^T) or
//   [K, N] (B_KN = 1); C and R [M, N] rows of stride ldc. All strides and offsets are in floats and
//   multiples of 4, so every load is one RGBA32F texel.
// Subgroup variant for lavapipe and GPUs (docs/LAVAPIPE.md §5, "sg2"): a subgroup of SGS lanes owns
// TM rows x 4*SGS columns, each lane TM x 4 outputs in TM vec4 accumulators. Per quad of k, each lane
// fetches TM/SGS texels of A (one row each) and shares them with subgroupShuffle from a constant
// lane, and fetches the 4 B texels of its own columns; each accumulator then takes its 4 k-updates
// back to back. No shared memory and no barriers: on lavapipe both cost as much as global loads.
#version 450
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle : require
#include "common.glsl"

#ifndef SGS
#define SGS 8
#endif
#ifndef TM
#define TM 16
#endif
#define AF (TM / SGS)  // A texels each lane fetches per k-quad
// Compile-time variants, not specialization constants: with spec constants for these lavapipe's
// loop came out 25% slower (spirv-opt cannot fold them at build time; measured 40 vs 52 GFLOP/s).
#ifndef B_KN
#define B_KN 0u      // 0: B is [N, K]; 1: B is [K, N]
#endif
#ifndef K_RAGGED
#define K_RAGGED 0u  // K % 4 != 0: the last k-quad is masked
#endif
#define GEMM_HAS_BIAS 1u
#define GEMM_HAS_RES 2u
#define GEMM_RAGGED_N 8u  // N % 4 != 0: the last quad of a row is written float by float

layout(binding = 0) uniform samplerBuffer a_tex;
layout(binding = 1) uniform samplerBuffer b_tex;
layout(binding = 2) uniform samplerBuffer bias_tex;
layout(binding = 3) uniform samplerBuffer r_tex;
layout(binding = 4) writeonly buffer CV { vec4 c_v[]; };
layout(binding = 4) writeonly buffer CS { float c_s[]; };

layout(push_constant) uniform Push {  // kernels::GemmPush
  uint M, N, K;
  uint lda, ldb, ldc;
  uint batch1, batch2;      // workgroup z = (z0 * batch1 + z1) * batch2 + z2
  uint sa0, sa1, sa2;       // per-batch-index offsets of A, B, C (floats)
  uint sb0, sb1, sb2;
  uint sc0, sc1, sc2;
  uint a_off, b_off, c_off; // base offsets (floats)
  float alpha, slope, gain;
  uint wn;                  // subgroups side by side along N in a workgroup
  uint act;                 // VMP_ACT_*
  uint flags;               // GEMM_HAS_BIAS | GEMM_HAS_RES | GEMM_RAGGED_N (and, for gemm_simple, 4 = B is [K, N])
} pc;

void main() {
  // Push constants are read once into locals: lavapipe turns every push-constant read into a
  // per-lane gather (docs/LAVAPIPE.md §3), far too slow for the inner loop.
  const uint M = pc.M, N = pc.N, K = pc.K, WN = pc.wn;
  if (WN == 0u || M == 0u) return;  // the all-zero warm-up dispatch (and no division by zero)
  const uint WM = gl_WorkGroupSize.x / (SGS * WN);  // subgroups stacked along M
  const uint sg = gl_SubgroupID;
  const uint lane = gl_SubgroupInvocationID;
  const uint col_base = (gl_WorkGroupID.x * WN + sg % WN) * (4u * SGS);
  const uint m0 = (gl_WorkGroupID.y * WM + sg / WN) * TM;
  // Whole subgroups leave together: every lane must take part in the shuffles.
  if (col_base >= N || m0 >= M) return;
  const uint n0 = col_base + 4u * lane;

  const uint z = gl_WorkGroupID.z;
  const uint z2 = z % pc.batch2, z1 = (z / pc.batch2) % pc.batch1, z0 = z / (pc.batch2 * pc.batch1);
  const uint a_base = pc.a_off + z0 * pc.sa0 + z1 * pc.sa1 + z2 * pc.sa2;
  const uint b_base = pc.b_off + z0 * pc.sb0 + z1 * pc.sb1 + z2 * pc.sb2;
  const uint c_base = pc.c_off + z0 * pc.sc0 + z1 * pc.sc1 + z2 * pc.sc2;

  // Texel indices of the rows this lane reads; the loop only adds the k-quad.
  int a_row[AF];
  [[unroll]] for (uint r = 0; r < AF; ++r) a_row[r] = int((a_base + min(m0 + lane + r * SGS, M - 1u) * pc.lda) >> 2);
  int b_at[4];
  int b_step = 0;
  if (B_KN == 0u) {
    [[unroll]] for (uint j = 0; j < 4u; ++j) b_at[j] = int((b_base + min(n0 + j, N - 1u) * pc.ldb) >> 2);
  } else {
    b_step = int(pc.ldb >> 2);
    b_at[0] = int((b_base + min(n0, (N - 1u) & ~3u)) >> 2);
  }

  vec4 acc[TM];
  [[unroll]] for (uint i = 0; i < TM; ++i) acc[i] = vec4(0.0);
  // One loop body for full quads and the ragged last one (masked when K % 4 != 0): a second copy of
  // the body would double lavapipe's JIT time.
  const int quads = int((K + 3u) >> 2);
  for (int q = 0; q < quads; ++q) {
    const uint valid = min(4u, K - uint(q) * 4u);
    // A select, not a multiply by 0: row padding may hold anything, NaN included, and NaN * 0 is NaN.
    const bvec4 kmask = greaterThan(uvec4(valid), uvec4(0u, 1u, 2u, 3u));
    vec4 av[AF];
    [[unroll]] for (uint r = 0; r < AF; ++r) av[r] = texelFetch(a_tex, a_row[r] + q);
    if (K_RAGGED != 0u && valid < 4u) {
      [[unroll]] for (uint r = 0; r < AF; ++r) av[r] = mix(vec4(0.0), av[r], kmask);
    }
    if (B_KN == 0u) {
      // This lane's 4 columns as k-vectors: each row's update is 4 dot products.
      vec4 b0 = texelFetch(b_tex, b_at[0] + q), b1 = texelFetch(b_tex, b_at[1] + q);
      vec4 b2 = texelFetch(b_tex, b_at[2] + q), b3 = texelFetch(b_tex, b_at[3] + q);
      if (K_RAGGED != 0u && valid < 4u) {
        b0 = mix(vec4(0.0), b0, kmask);
        b1 = mix(vec4(0.0), b1, kmask);
        b2 = mix(vec4(0.0), b2, kmask);
        b3 = mix(vec4(0.0), b3, kmask);
      }
      [[unroll]] for (uint i = 0; i < TM; ++i) {
        const vec4 a = subgroupShuffle(av[i / SGS], i % SGS);
        acc[i] += vec4(dot(a, b0), dot(a, b1), dot(a, b2), dot(a, b3));
      }
    } else {
      // Rows 4q..4q+3 of B at this lane's 4 columns; rows at or past K are never read.
      const int row = b_at[0] + q * 4 * b_step;
      const vec4 b0 = texelFetch(b_tex, row);
      vec4 b1, b2, b3;
      if (K_RAGGED == 0u) {
        b1 = texelFetch(b_tex, row + b_step);
        b2 = texelFetch(b_tex, row + 2 * b_step);
        b3 = texelFetch(b_tex, row + 3 * b_step);
      } else {
        b1 = valid > 1u ? texelFetch(b_tex, row + b_step) : vec4(0.0);
        b2 = valid > 2u ? texelFetch(b_tex, row + 2 * b_step) : vec4(0.0);
        b3 = valid > 3u ? texelFetch(b_tex, row + 3 * b_step) : vec4(0.0);
      }
      [[unroll]] for (uint i = 0; i < TM; ++i) {
        const vec4 a = subgroupShuffle(av[i / SGS], i % SGS);
        acc[i] += a.x * b0 + a.y * b1 + a.z * b2 + a.w * b3;
      }
    }
  }

  if (n0 >= N) return;
  // Epilogue options, fixed per pipeline where the launcher says so (common.glsl, vmp_act).
  const uint act = vmp_act(pc.act), flags = vmp_flags(pc.flags);
  const vec4 bias = (flags & GEMM_HAS_BIAS) != 0u ? texelFetch(bias_tex, int(n0 >> 2)) : vec4(0.0);
  const uint ldc = pc.ldc;
  const float alpha = pc.alpha, slope = pc.slope, gain = pc.gain;
  const bool full = (flags & GEMM_RAGGED_N) == 0u || n0 + 4u <= N;
  [[unroll]] for (uint i = 0; i < TM; ++i) {
    const uint m = m0 + i;
    if (m < M) {
      const uint at = c_base + m * ldc + n0;
      vec4 v = vmp_activate(alpha * acc[i] + bias, act, slope, gain);
      if ((flags & GEMM_HAS_RES) != 0u) v += texelFetch(r_tex, int(at >> 2));
      // No loop here: a loop inside this unrolled one stops the unrolling, and acc[] indexed by a
      // variable is moved to memory for the whole shader (measured: 3x slower on lavapipe).
      if (full) {
        c_v[at >> 2] = v;
      } else {
        c_s[at] = v.x;
        if (n0 + 1u < N) c_s[at + 1u] = v.y;
        if (n0 + 2u < N) c_s[at + 2u] = v.z;
      }
    }
  }
}
