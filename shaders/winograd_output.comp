// SPDX-License-Identifier: MIT
// Winograd F(2x2, 3x3), step 3 of 3: the output transform with conv2d's epilogue. The GEMM left 16
// matrices M[k][tile][ldo] (M_k = V_k U_k); every tile's 2x2 outputs are Y = A^T m A,
//   A^T = [1 1 1 0; 0 1 -1 -1],
// then bias, activation and residual exactly as conv2d.comp applies them. One invocation per
// (tile, output channel quad); a ragged last quad writes only its real channels, and tiles that
// hang over the image's right or bottom edge (odd Ho or Wo) write only the pixels inside.
#version 450
#include "common.glsl"

layout(binding = 0) uniform samplerBuffer m_tex;     // [16, tiles, ldo]
layout(binding = 1) uniform samplerBuffer bias_tex;  // [Cout]
layout(binding = 2) uniform samplerBuffer r_tex;     // residual, [N, Ho, Wo, ldo]
layout(binding = 3) writeonly buffer OV { vec4 o_v[]; };

layout(push_constant) uniform Push {  // kernels::WinogradPush
  uint N, H, W, Cp, Cin;
  uint Ho, Wo, tiles_y, tiles_x, pad;
  uint Cout, ldo, act, flags;  // flags: 1 bias, 2 residual, 4 activation after the residual
  float slope, gain;
} pc;

void main() {
  const uint oq = pc.ldo >> 2, tx_n = pc.tiles_x, ty_n = pc.tiles_y;
  const uint tiles = pc.N * ty_n * tx_n;
  const uint g = vmp_global_index();
  if (g >= tiles * oq) return;
  const uint q = g % oq, t = g / oq;
  const uint tx = t % tx_n, ty = (t / tx_n) % ty_n, n = t / (tx_n * ty_n);
  const uint stride = tiles * oq;

  vec4 m[4][4];
  uint at = t * oq + q;
  [[unroll]] for (int i = 0; i < 4; ++i)
    [[unroll]] for (int j = 0; j < 4; ++j) {
      m[i][j] = texelFetch(m_tex, int(at));
      at += stride;
    }
  // Rows: s = A^T m (2 x 4), then columns: y = s A (2 x 2).
  vec4 s[2][4];
  [[unroll]] for (int j = 0; j < 4; ++j) {
    s[0][j] = m[0][j] + m[1][j] + m[2][j];
    s[1][j] = m[1][j] - m[2][j] - m[3][j];
  }
  vec4 y[2][2];
  [[unroll]] for (int i = 0; i < 2; ++i) {
    y[i][0] = s[i][0] + s[i][1] + s[i][2];
    y[i][1] = s[i][1] - s[i][2] - s[i][3];
  }

  const uint flags = vmp_flags(pc.flags), act = vmp_act(pc.act), Cout = pc.Cout, ldo = pc.ldo;
  const float slope = pc.slope, gain = pc.gain;
  const uint c0 = q * 4u;
  const vec4 bias = (flags & 1u) != 0u ? texelFetch(bias_tex, int(q)) : vec4(0.0);
  // The last quad's padding channels are written as zero (one vec4 store, as conv2d.comp).
  const bvec4 real = lessThan(uvec4(c0) + uvec4(0u, 1u, 2u, 3u), uvec4(Cout));
  [[unroll]] for (uint i = 0u; i < 2u; ++i)
    [[unroll]] for (uint j = 0u; j < 2u; ++j) {
      const uint oy = ty * 2u + i, ox = tx * 2u + j;
      if (oy < pc.Ho && ox < pc.Wo) {
        const uint o = ((n * pc.Ho + oy) * pc.Wo + ox) * ldo + c0;
        vec4 v = y[i][j] + bias;
        if ((flags & 6u) == 6u) {
          v = vmp_activate(v + texelFetch(r_tex, int(o >> 2)), act, slope, gain);
        } else {
          v = vmp_activate(v, act, slope, gain);
          if ((flags & 2u) != 0u) v += texelFetch(r_tex, int(o >> 2));
        }
        o_v[o >> 2] = mix(vec4(0.0), v, real);
      }
    }
}
