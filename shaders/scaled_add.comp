// SPDX-License-Identifier: MIT
// out = act(alpha * x + beta * y) over n floats; each invocation owns one group of 4.
#version 450
#include "common.glsl"

layout(binding = 0) uniform samplerBuffer x_tex;  // RGBA32F
layout(binding = 1) uniform samplerBuffer y_tex;  // RGBA32F
layout(binding = 2) writeonly buffer OutV { vec4 out_v[]; };
layout(binding = 2) writeonly buffer OutS { float out_s[]; };  // same binding, for the ragged tail

layout(push_constant) uniform Push {  // kernels::ScaledAdd::Push
  uint n;
  float alpha;
  float beta;
  uint act;  // VMP_ACT_*; slope and gain are not taken (leaky_gain would use 0.2 and 1)
} pc;

void main() {
  const uint q = vmp_global_index();
  const uint first = q * 4u;
  if (first >= pc.n) return;
  const vec4 r = vmp_activate(pc.alpha * texelFetch(x_tex, int(q)) + pc.beta * texelFetch(y_tex, int(q)), vmp_act(pc.act), 0.2, 1.0);
  if (first + 4u <= pc.n) {
    out_v[q] = r;
  } else {
    for (uint i = 0u; first + i < pc.n; ++i) out_s[first + i] = r[i];
  }
}
