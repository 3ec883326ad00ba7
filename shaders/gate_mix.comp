// SPDX-License-Identifier: MIT
// MAED's "parallel" mixing of spatial and temporal attention: per frame and channel a two-way softmax
// of the gate logits (interleaved: g[f, 2c] for spatial, g[f, 2c+1] for temporal) weighs the two:
// out[f, n, c] = xs[f, n, c] * a0 + xt[f, n, c] * a1. One texel of 4 channels per invocation.
#version 450
#include "common.glsl"

layout(binding = 0) uniform samplerBuffer xs_tex;  // [F, N, C]
layout(binding = 1) uniform samplerBuffer xt_tex;  // [F, N, C]
layout(binding = 2) uniform samplerBuffer g_tex;   // [F, ldg], 2C used
layout(binding = 3) writeonly buffer Out { vec4 out_v[]; };

layout(push_constant) uniform Push {  // kernels::GateMixPush
  uint frames, tokens, cq, ldg_quads;
} pc;

void main() {
  const uint i = vmp_global_index(), cq = pc.cq;
  if (i >= pc.frames * pc.tokens * cq) return;
  const uint q = i % cq, f = i / (cq * pc.tokens);
  // Channels 4q..4q+3 have their logits in texels 2q (channels 4q, 4q+1) and 2q+1 (4q+2, 4q+3).
  const vec4 g0 = texelFetch(g_tex, int(f * pc.ldg_quads + 2u * q));
  const vec4 g1 = texelFetch(g_tex, int(f * pc.ldg_quads + 2u * q + 1u));
  const vec4 s = vec4(g0.x, g0.z, g1.x, g1.z), t = vec4(g0.y, g0.w, g1.y, g1.w);
  const vec4 m = max(s, t);
  const vec4 es = exp(s - m), et = exp(t - m);
  const vec4 a0 = es / (es + et), a1 = et / (es + et);
  out_v[i] = texelFetch(xs_tex, int(i)) * a0 + texelFetch(xt_tex, int(i)) * a1;
}
