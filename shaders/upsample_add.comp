// SPDX-License-Identifier: MIT
// HRNet fuse step on NHWC4: out[n, y, x, :] = act(a[n, y, x, :] + b[n, y / f, x / f, :]), nearest
// upsampling of b by an integer factor f (1, 2, 4, 8); f = 1 is a plain add. One pixel per
// invocation, all its channel quads: the index arithmetic (integer divisions, which lavapipe runs
// lane by lane) is paid once per pixel rather than once per texel (HRNet-W32's 49 of them: 24.4 -> 11.6 ms).
#version 450
#include "common.glsl"

layout(binding = 0) uniform samplerBuffer a_tex;  // [N, H, W, Cp]
layout(binding = 1) uniform samplerBuffer b_tex;  // [N, H/f, W/f, Cp]
layout(binding = 2) writeonly buffer Out { vec4 out_v[]; };

layout(push_constant) uniform Push {  // kernels::UpsampleAddPush
  uint N, H, W, cq, factor, act;
} pc;

void main() {
  const uint pix = vmp_global_index(), cq = pc.cq, W = pc.W, H = pc.H;
  if (pix >= pc.N * H * W) return;
  const uint x = pix % W, y = (pix / W) % H, n = pix / (W * H);
  const uint f = pc.factor, act = vmp_act(pc.act);
  const int src = int(((n * (H / f) + y / f) * (W / f) + x / f) * cq), dst = int(pix * cq);
  for (uint q = 0u; q < cq; ++q)
    out_v[dst + int(q)] = vmp_activate(texelFetch(a_tex, dst + int(q)) + texelFetch(b_tex, src + int(q)), act, 0.0, 1.0);
}
