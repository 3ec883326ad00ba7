// SPDX-License-Identifier: MIT
// z[b, c] = mu[b, c] + exp(logvar[b, c] / 2) * eps[b, c]; mu and logvar are rows of any stride (e.g.
// the mu and sigma tokens of the motion encoder's output), z and eps are [B, C]. 4 channels per invocation.
#version 450
#include "common.glsl"

layout(binding = 0) uniform samplerBuffer mu_tex;
layout(binding = 1) uniform samplerBuffer logvar_tex;
layout(binding = 2) uniform samplerBuffer eps_tex;
layout(binding = 3) writeonly buffer Out { vec4 z_v[]; };

layout(push_constant) uniform Push {  // kernels::ReparameterizePush
  uint B, C;
  uint mu_off, mu_ld, lv_off, lv_ld;  // floats, multiples of 4
} pc;

void main() {
  const uint g = vmp_global_index(), cq = pc.C >> 2;
  if (g >= pc.B * cq) return;
  const uint b = g / cq, q = g % cq;
  const vec4 mu = texelFetch(mu_tex, int((pc.mu_off + b * pc.mu_ld) >> 2) + int(q));
  const vec4 lv = texelFetch(logvar_tex, int((pc.lv_off + b * pc.lv_ld) >> 2) + int(q));
  z_v[g] = mu + exp(0.5 * lv) * texelFetch(eps_tex, int(g));
}
