// SPDX-License-Identifier: MIT
// A reshape whose last axis changes, on row-padded tensors: element e of the dense row-major order
// moves from row e / Cin, column e % Cin (rows padded to round_up4(Cin)) to row e / Cout, column
// e % Cout (rows padded to round_up4(Cout)). Reshapes that keep the padded layout are aliases and
// never get here. One invocation per output quad; padding columns are written as zero.
#version 450
#include "common.glsl"

layout(binding = 0) uniform samplerBuffer x_tex;
layout(binding = 1) writeonly buffer Out { vec4 out_v[]; };

layout(push_constant) uniform Push {  // kernels::ReshapePush
  uint rows_out, cin, cout, cq_in, cq_out;
} pc;

void main() {
  const uint g = vmp_global_index();
  if (g >= pc.rows_out * pc.cq_out) return;
  const uint q = g % pc.cq_out, row = g / pc.cq_out;
  vec4 v = vec4(0.0);
  for (uint k = 0u; k < 4u; ++k) {
    const uint col = q * 4u + k;
    if (col >= pc.cout) break;
    const uint e = row * pc.cout + col, r = e / pc.cin, c = e % pc.cin;
    v[k] = texelFetch(x_tex, int(r * pc.cq_in + c / 4u))[c % 4u];
  }
  out_v[g] = v;
}
