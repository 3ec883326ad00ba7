// SPDX-License-Identifier: MIT
// HRNet fuse step on NHWC4: out[n, y, x, :] = act(a[n, y, x, :] + b[n, y / f, x / f, :]), nearest
// upsampling of b by an integer factor f (1, 2, 4, 8); f = 1 is a plain add. One texel per invocation.
#version 450
#include "common.glsl"

layout(binding = 0) uniform samplerBuffer a_tex;  // [N, H, W, Cp]
layout(binding = 1) uniform samplerBuffer b_tex;  // [N, H/f, W/f, Cp]
layout(binding = 2) writeonly buffer Out { vec4 out_v[]; };

layout(push_constant) uniform Push {  // kernels::UpsampleAddPush
  uint N, H, W, cq, factor, act;
} pc;

void main() {
  const uint g = vmp_global_index(), cq = pc.cq;
  if (g >= pc.N * pc.H * pc.W * cq) return;
  const uint q = g % cq, pix = g / cq, x = pix % pc.W, y = (pix / pc.W) % pc.H, n = pix / (pc.W * pc.H);
  const uint f = pc.factor, hb = pc.H / f, wb = pc.W / f;
  const uint src = ((n * hb + y / f) * wb + x / f) * cq + q;
  out_v[g] = vmp_activate(texelFetch(a_tex, int(g)) + texelFetch(b_tex, int(src)), pc.act, 0.0, 1.0);
}
