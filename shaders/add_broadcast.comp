// SPDX-License-Identifier: MIT
// out[i] = x[i] + y[i % period] over n floats (n, period multiples of 4): a [T, C] table added to
// every sample of [B, T, C] (positional encodings), or a bias row added to every token.
#version 450
#include "common.glsl"

layout(binding = 0) uniform samplerBuffer x_tex;
layout(binding = 1) uniform samplerBuffer y_tex;
layout(binding = 2) writeonly buffer Out { vec4 out_v[]; };

layout(push_constant) uniform Push {  // kernels::AddBroadcastPush
  uint quads, period_quads, y_off_quads;
} pc;

void main() {
  const uint q = vmp_global_index();
  if (q >= pc.quads) return;
  out_v[q] = texelFetch(x_tex, int(q)) + texelFetch(y_tex, int(pc.y_off_quads + q % pc.period_quads));
}
