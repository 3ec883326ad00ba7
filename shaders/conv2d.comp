// SPDX-License-Identifier: MIT
// 2-D convolution as an implicit GEMM on NHWC tensors whose channels are padded to 4 ("NHWC4"):
//   out[n, oy, ox, co] = act(sum_{ky, kx, ci} x[n, oy*s - p + ky, ox*s - p + kx, ci] * W[co, ci, ky, kx]
//                            + bias[co]) + residual[n, oy, ox, co]
// GEMM view: M = N*Ho*Wo output pixels, K = KH*KW*Cp taps x channels, N = Cout. The weights are
// packed at load time (kernels::pack_conv_weight) as B [K, round_up4(Cout)], the layout the GEMM
// streams fastest. The core is gemm.comp's subgroup kernel (docs/LAVAPIPE.md §5): a subgroup owns
// TM output pixels x 4*SGS output channels; A texels (4 input channels of one pixel at one tap) are
// fetched once per lane and shared with subgroupShuffle. Taps outside the image read as zero.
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
#ifndef NARROW
#define NARROW 0u    // 1: Cout <= 2*SGS; the subgroup splits into two halves (below)
#endif
// NARROW: with Cout <= 2*SGS, half the lanes of a full-width subgroup would own no channel (HRNet's
// 32-channel branch at 16-lane subgroups). Instead each half of the subgroup owns 4*SGS/2 channels
// of its own TM pixels: the subgroup takes 2*TM pixels, each lane fetches twice the A texels, and
// a row's A value comes by two shuffles from the same constant lane (one per half) and a select.
#define HALVES (NARROW != 0u ? 2u : 1u)
#define HALF_LANES (SGS / HALVES)
// A texels each lane fetches a k-quad: its rows of the subgroup's HALVES x TM pixels. Short tiles
// (TM < SGS, for layers of few output pixels) still fetch one, of which only TM lanes' are used.
#define AF ((HALVES * TM + SGS - 1u) / SGS)
#ifndef C_RAGGED
#define C_RAGGED 0u  // Cin % 4 != 0: the last channel quad is masked (its padding may hold anything)
#endif

layout(binding = 0) uniform samplerBuffer x_tex;     // [N, H, W, Cp]
layout(binding = 1) uniform samplerBuffer w_tex;     // [KH*KW*Cp, ldb]
layout(binding = 2) uniform samplerBuffer bias_tex;  // [Cout]
layout(binding = 3) uniform samplerBuffer r_tex;     // residual, [N, Ho, Wo, ldb]
layout(binding = 4) writeonly buffer OV { vec4 o_v[]; };

layout(push_constant) uniform Push {  // kernels::Conv2dPush
  uint N, H, W, Cp, Cin;
  uint Ho, Wo, Cout, ldb;
  uint KH, KW, stride, pad;
  uint wn, act, flags;               // flags: 1 bias, 2 residual, 4 activation after the residual
                                     // (both also fixed per pipeline: common.glsl, vmp_act)
  float slope, gain;
} pc;

void main() {
  const uint WN = pc.wn;
  if (WN == 0u || pc.N == 0u) return;  // the all-zero warm-up dispatch
  const uint M = pc.N * pc.Ho * pc.Wo, Cout = pc.Cout;
  const uint WM = gl_WorkGroupSize.x / (SGS * WN);
  const uint sg = gl_SubgroupID, lane = gl_SubgroupInvocationID;
  const uint col_base = (gl_WorkGroupID.x * WN + sg % WN) * (4u * HALF_LANES);
  const uint m0 = (gl_WorkGroupID.y * WM + sg / WN) * (HALVES * TM);
  if (col_base >= Cout || m0 >= M) return;  // whole subgroups only
  // Which half of the subgroup this lane is in, and its channel quad there; 0 and the lane itself
  // unless NARROW (written so that the full-width kernels compute nothing extra).
  const uint half_index = NARROW != 0u ? lane / HALF_LANES : 0u;
  const bvec4 upper = bvec4(half_index != 0u);
  const uint n0 = col_base + 4u * (NARROW != 0u ? lane % HALF_LANES : lane);

  const uint H = pc.H, W = pc.W, cq_count = pc.Cp >> 2, KW = pc.KW, taps = pc.KH * pc.KW;
  // Per A row this lane fetches: image base texel and the top-left input coordinate.
  int pix_base[AF];
  int iy0[AF], ix0[AF];
  bool row_ok[AF];
  [[unroll]] for (uint r = 0; r < AF; ++r) {
    const uint m = m0 + lane + r * SGS;
    row_ok[r] = m < M;
    const uint mm = min(m, M - 1u);
    const uint ox = mm % pc.Wo, oy = (mm / pc.Wo) % pc.Ho, n = mm / (pc.Wo * pc.Ho);
    pix_base[r] = int(n * H * W);
    iy0[r] = int(oy * pc.stride) - int(pc.pad);
    ix0[r] = int(ox * pc.stride) - int(pc.pad);
  }
  const int b_step = int(pc.ldb >> 2);
  const int b_col = int(min(n0, (Cout - 1u) & ~3u) >> 2);
  const uint last_valid = pc.Cin - (cq_count - 1u) * 4u;  // channels in the last quad
  const bvec4 cmask = greaterThan(uvec4(last_valid), uvec4(0u, 1u, 2u, 3u));

  vec4 acc[TM];
  [[unroll]] for (uint i = 0; i < TM; ++i) acc[i] = vec4(0.0);
  for (uint t = 0u; t < taps; ++t) {
    const int ky = int(t / KW), kx = int(t % KW);
    int a_at[AF];
    bool inside[AF];
    [[unroll]] for (uint r = 0; r < AF; ++r) {
      const int iy = iy0[r] + ky, ix = ix0[r] + kx;
      inside[r] = row_ok[r] && iy >= 0 && iy < int(H) && ix >= 0 && ix < int(W);
      a_at[r] = inside[r] ? ((pix_base[r] + iy * int(W) + ix) * int(cq_count)) : 0;
    }
    int b_row = (int(t * pc.Cp) * b_step) + b_col;
    for (uint q = 0u; q < cq_count; ++q) {
      vec4 av[AF];
      [[unroll]] for (uint r = 0; r < AF; ++r)
        av[r] = mix(vec4(0.0), texelFetch(x_tex, a_at[r] + int(q)), bvec4(inside[r]));
      if (C_RAGGED != 0u && q == cq_count - 1u) {
        [[unroll]] for (uint r = 0; r < AF; ++r) av[r] = mix(vec4(0.0), av[r], cmask);
      }
      const vec4 b0 = texelFetch(w_tex, b_row);
      const vec4 b1 = texelFetch(w_tex, b_row + b_step);
      const vec4 b2 = texelFetch(w_tex, b_row + 2 * b_step);
      const vec4 b3 = texelFetch(w_tex, b_row + 3 * b_step);
      b_row += 4 * b_step;
      [[unroll]] for (uint i = 0; i < TM; ++i) {
        vec4 a = subgroupShuffle(av[i / SGS], i % SGS);
        if (NARROW != 0u) a = mix(a, subgroupShuffle(av[(TM + i) / SGS], (TM + i) % SGS), upper);
        acc[i] += a.x * b0 + a.y * b1 + a.z * b2 + a.w * b3;
      }
    }
  }

  if (n0 >= Cout) return;
  const uint act = vmp_act(pc.act), flags = vmp_flags(pc.flags), ldo = pc.ldb;
  const float slope = pc.slope, gain = pc.gain;
  const vec4 bias = (flags & 1u) != 0u ? texelFetch(bias_tex, int(n0 >> 2)) : vec4(0.0);
  // The last quad's padding channels are written as zero: one vec4 store per row, no scalar path
  // (lavapipe would run it for every row, taken or not). Rows are round_up4(Cout) floats apart.
  const bvec4 real = lessThan(uvec4(n0) + uvec4(0u, 1u, 2u, 3u), uvec4(Cout));
  [[unroll]] for (uint i = 0; i < TM; ++i) {
    const uint m = m0 + half_index * TM + i;
    if (m < M) {
      const uint at = m * ldo + n0;
      vec4 v = acc[i] + bias;
      if ((flags & 6u) == 6u) {  // residual, then activation: ReLU(conv + identity) in ResNet blocks
        v = vmp_activate(v + texelFetch(r_tex, int(at >> 2)), act, slope, gain);
      } else {
        v = vmp_activate(v, act, slope, gain);
        if ((flags & 2u) != 0u) v += texelFetch(r_tex, int(at >> 2));
      }
      o_v[at >> 2] = mix(vec4(0.0), v, real);
    }
  }
}
