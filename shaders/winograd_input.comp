// SPDX-License-Identifier: MIT
// Winograd F(2x2, 3x3), step 1 of 3: the input transform. For every 2x2 tile of the output and every
// channel quad, the 4x4 input patch d under it becomes V = B^T d B (16 values), stored as 16 matrices
// V[k][tile][Cp] that the batched GEMM (step 2) multiplies by the transformed weights U[k][Cp][Cout].
//   B^T = [1 0 -1 0; 0 1 1 0; 0 -1 1 0; 0 1 0 -1]
// Taps outside the image read as zero; so do the channels of a ragged last quad (the padding of x may
// hold anything, and 0 * NaN would poison the GEMM's sums). One invocation per (tile, channel quad),
// the quads of a tile side by side: the integer divisions are paid once per 16 fetches.
#version 450
#include "common.glsl"

layout(binding = 0) uniform samplerBuffer x_tex;  // [N, H, W, Cp]
layout(binding = 1) writeonly buffer VV { vec4 v_out[]; };  // [16, tiles, Cp]

layout(push_constant) uniform Push {  // kernels::WinogradPush
  uint N, H, W, Cp, Cin;
  uint Ho, Wo, tiles_y, tiles_x, pad;
  uint Cout, ldo, act, flags;
  float slope, gain;
} pc;

void main() {
  const uint cq = pc.Cp >> 2, tx_n = pc.tiles_x, ty_n = pc.tiles_y;
  const uint tiles = pc.N * ty_n * tx_n;
  const uint g = vmp_global_index();
  if (g >= tiles * cq) return;  // (the all-zero warm-up dispatch too)
  const uint q = g % cq, t = g / cq;
  const uint tx = t % tx_n, ty = (t / tx_n) % ty_n, n = t / (tx_n * ty_n);
  const int H = int(pc.H), W = int(pc.W);
  const int y0 = int(ty * 2u) - int(pc.pad), x0 = int(tx * 2u) - int(pc.pad);
  const int base = int(n) * H * W;
  const uint last_valid = pc.Cin - (cq - 1u) * 4u;
  const bvec4 keep = q == cq - 1u ? greaterThan(uvec4(last_valid), uvec4(0u, 1u, 2u, 3u)) : bvec4(true);

  vec4 d[4][4];
  [[unroll]] for (int i = 0; i < 4; ++i) {
    const int iy = y0 + i;
    [[unroll]] for (int j = 0; j < 4; ++j) {
      const int ix = x0 + j;
      const bool inside = iy >= 0 && iy < H && ix >= 0 && ix < W;
      const int at = inside ? (base + iy * W + ix) * int(cq) + int(q) : 0;
      d[i][j] = inside ? mix(vec4(0.0), texelFetch(x_tex, at), keep) : vec4(0.0);
    }
  }
  // Rows: e = B^T d.
  vec4 e[4][4];
  [[unroll]] for (int j = 0; j < 4; ++j) {
    e[0][j] = d[0][j] - d[2][j];
    e[1][j] = d[1][j] + d[2][j];
    e[2][j] = d[2][j] - d[1][j];
    e[3][j] = d[1][j] - d[3][j];
  }
  // Columns: V = e B, written as matrix k = 4 i + j.
  const uint stride = tiles * cq;  // texels between consecutive matrices
  uint at = t * cq + q;
  [[unroll]] for (int i = 0; i < 4; ++i) {
    v_out[at] = e[i][0] - e[i][2];
    v_out[at + stride] = e[i][1] + e[i][2];
    v_out[at + 2u * stride] = e[i][2] - e[i][1];
    v_out[at + 3u * stride] = e[i][1] - e[i][3];
    at += 4u * stride;
  }
}
