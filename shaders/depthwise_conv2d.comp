// SPDX-License-Identifier: MIT
// Depthwise 2-D convolution on NHWC4 tensors (channels padded to 4), as TFLite's DEPTHWISE_CONV_2D
// with depth multiplier 1 (MobileNet / BlazePose blocks):
//   out[n, oy, ox, c] = act(sum_{ky, kx} x[n, oy*s - pad_y + ky, ox*s - pad_x + kx, c] * w[ky, kx, c] + bias[c])
// Taps outside the image read as zero. It is memory-bound (KH*KW multiply-adds per loaded value at
// best), so the work is laid out for the loads: one invocation owns one channel quad of PIX output
// pixels along a row, the quads of one pixel on neighbouring lanes (contiguous texels), and reuses
// each input texel for every output pixel of its run that covers it. The weights of a quad stay in
// registers for the whole run. Compiled with KS and ST (kernel side and stride) it is the unrolled
// variant below; without, the general one (any kernel up to KMAX, any stride).
#version 450
#include "common.glsl"

#ifndef PIX
#define PIX 4u
#endif
#ifndef KMAX
#define KMAX 5u  // largest kernel side compiled for (BlazePose uses 3 and 5)
#endif

layout(binding = 0) uniform samplerBuffer x_tex;  // [N, H, W, Cp]
layout(binding = 1) uniform samplerBuffer w_tex;  // [KH * KW, Cp]
layout(binding = 2) uniform samplerBuffer b_tex;  // [Cp]
layout(binding = 3) writeonly buffer Out { vec4 out_v[]; };  // [N, Ho, Wo, Cp]

layout(push_constant) uniform Push {  // kernels::DepthwiseConv2dPush
  uint N, H, W, cq, C;
  uint Ho, Wo, KH, KW, stride;
  uint pad_y, pad_x, act, flags;  // flags: 1 bias
} pc;

#ifdef KS
// The variants for BlazePose's kernels: KS x KS at stride ST, known when compiled, so that every loop
// unrolls and the weights and the row of input columns a run needs stay in registers (no array
// indexed at run time, which lavapipe would keep in memory). An invocation owns ROWS x PIX outputs:
// each input texel is loaded once for every output of the block that uses it, so the loads per
// output fall from KS * (PIX - 1 + KS) / PIX (one row) to about that over ROWS (docs/PERFORMANCE.md).
#ifndef ROWS
#define ROWS 1u
#endif
void main() {
  const uint g = vmp_global_index(), cq = pc.cq, Wo = pc.Wo, Ho = pc.Ho;
  const uint runs_per_row = (Wo + PIX - 1u) / PIX, row_blocks = (Ho + ROWS - 1u) / ROWS;
  if (g >= pc.N * row_blocks * runs_per_row * cq) return;
  const uint q = g % cq, run = g / cq;
  const uint ox0 = (run % runs_per_row) * PIX, oy0 = ((run / runs_per_row) % row_blocks) * ROWS;
  const uint n = run / (runs_per_row * row_blocks);
  const int H = int(pc.H), W = int(pc.W);
  const vec4 bias = (vmp_flags(pc.flags) & 1u) != 0u ? texelFetch(b_tex, int(q)) : vec4(0.0);
  const uint act = vmp_act(pc.act);
  vec4 wt[KS * KS];
  [[unroll]] for (uint t = 0u; t < KS * KS; ++t) wt[t] = texelFetch(w_tex, int(t * cq + q));
  vec4 acc[ROWS * PIX];
  [[unroll]] for (uint p = 0u; p < ROWS * PIX; ++p) acc[p] = bias;
  const int ix_first = int(ox0 * ST) - int(pc.pad_x);
  const uint SPAN = (PIX - 1u) * ST + KS, IN_ROWS = (ROWS - 1u) * ST + KS;
  [[unroll]] for (uint i = 0u; i < IN_ROWS; ++i) {
    const int iy = int(oy0 * ST + i) - int(pc.pad_y);
    const bool row_in = iy >= 0 && iy < H;
    const int row = (int(n) * H + clamp(iy, 0, H - 1)) * W;
    vec4 col[SPAN];
    [[unroll]] for (uint c = 0u; c < SPAN; ++c) {
      const int ix = ix_first + int(c);
      col[c] = (row_in && ix >= 0 && ix < W) ? texelFetch(x_tex, (row + ix) * int(cq) + int(q)) : vec4(0.0);
    }
    // Output row r uses this input row at tap ky = i - r * ST (known once unrolled).
    [[unroll]] for (uint r = 0u; r < ROWS; ++r) {
      const int ky = int(i) - int(r * ST);
      if (ky >= 0 && ky < int(KS)) {
        [[unroll]] for (uint kx = 0u; kx < KS; ++kx)
          [[unroll]] for (uint p = 0u; p < PIX; ++p) acc[r * PIX + p] += col[p * ST + kx] * wt[uint(ky) * KS + kx];
      }
    }
  }
  const bvec4 real = lessThan(uvec4(q * 4u) + uvec4(0u, 1u, 2u, 3u), uvec4(pc.C));
  [[unroll]] for (uint r = 0u; r < ROWS; ++r) {
    const uint base = ((n * Ho + oy0 + r) * Wo) * cq + q;
    [[unroll]] for (uint p = 0u; p < PIX; ++p) {
      if (oy0 + r < Ho && ox0 + p < Wo)
        out_v[base + (ox0 + p) * cq] = mix(vec4(0.0), vmp_activate(acc[r * PIX + p], act, 0.2, 1.0), real);
    }
  }
}
#else
void main() {
  const uint g = vmp_global_index(), cq = pc.cq, Wo = pc.Wo;
  const uint runs_per_row = (Wo + PIX - 1u) / PIX;
  if (g >= pc.N * pc.Ho * runs_per_row * cq) return;
  const uint q = g % cq, run = g / cq;
  const uint ox0 = (run % runs_per_row) * PIX, oy = (run / runs_per_row) % pc.Ho, n = run / (runs_per_row * pc.Ho);
  const uint KH = pc.KH, KW = pc.KW, s = pc.stride, H = pc.H, W = pc.W;

  vec4 wt[KMAX * KMAX];
  for (uint t = 0u; t < KH * KW; ++t) wt[t] = texelFetch(w_tex, int(t * cq + q));
  const vec4 bias = (vmp_flags(pc.flags) & 1u) != 0u ? texelFetch(b_tex, int(q)) : vec4(0.0);
  const uint act = vmp_act(pc.act);
  vec4 acc[PIX];
  [[unroll]] for (uint p = 0u; p < PIX; ++p) acc[p] = bias;

  const int ix_first = int(ox0 * s) - int(pc.pad_x);
  // The input columns the run touches: (PIX - 1) * s + KW of them.
  const uint span = (PIX - 1u) * s + KW;
  for (uint ky = 0u; ky < KH; ++ky) {
    const int iy = int(oy * s + ky) - int(pc.pad_y);
    if (iy < 0 || iy >= int(H)) continue;
    const int row = int((n * H + uint(iy)) * W);
    for (uint c = 0u; c < span; ++c) {
      const int ix = ix_first + int(c);
      if (ix < 0 || ix >= int(W)) continue;
      const vec4 v = texelFetch(x_tex, (row + ix) * int(cq) + int(q));
      // Output p uses this column at tap kx = c - p*s, when 0 <= kx < KW.
      [[unroll]] for (uint p = 0u; p < PIX; ++p) {
        const int kx = int(c) - int(p * s);
        if (kx >= 0 && kx < int(KW)) acc[p] += v * wt[ky * KW + uint(kx)];
      }
    }
  }
  // Padding channels of the last quad are written as zero whatever the input padding held.
  const bvec4 real = lessThan(uvec4(q * 4u) + uvec4(0u, 1u, 2u, 3u), uvec4(pc.C));
  const uint base = ((n * pc.Ho + oy) * Wo) * cq + q;
  [[unroll]] for (uint p = 0u; p < PIX; ++p) {
    if (ox0 + p < Wo) out_v[base + (ox0 + p) * cq] = mix(vec4(0.0), vmp_activate(acc[p], act, 0.2, 1.0), real);
  }
}
#endif
