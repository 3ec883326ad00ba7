// SPDX-License-Identifier: MIT
// out = act(x) over n floats (GELU-erf, ReLU, leaky ReLU with gain); 4 per invocation.
#version 450
#include "common.glsl"

layout(binding = 0) uniform samplerBuffer x_tex;
layout(binding = 1) writeonly buffer OutV { vec4 out_v[]; };
layout(binding = 1) writeonly buffer OutS { float out_s[]; };

layout(push_constant) uniform Push {  // kernels::ActivationPush
  uint n, act;
  float slope, gain;
} pc;

void main() {
  const uint q = vmp_global_index(), first = q * 4u;
  if (first >= pc.n) return;
  const vec4 v = vmp_activate(texelFetch(x_tex, int(q)), vmp_act(pc.act), pc.slope, pc.gain);
  if (first + 4u <= pc.n) {
    out_v[q] = v;
  } else {
    out_s[first] = v.x;
    if (first + 1u < pc.n) out_s[first + 1u] = v.y;
    if (first + 2u < pc.n) out_s[first + 2u] = v.z;
  }
}
