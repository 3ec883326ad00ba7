// SPDX-License-Identifier: MIT
// out[b, c] = sum_t valid[b, t] * x[b, t, c] / sum_t valid[b, t], valid = mask > 0.5 (1 = a real
// frame). A sample with no valid frame gives NaN (0 / 0), so a caller cannot mistake it for data.
#version 450
#include "common.glsl"

layout(binding = 0) uniform samplerBuffer x_tex;     // x[b, t, c] at b*sb + t*st + c
layout(binding = 1) uniform samplerBuffer mask_tex;  // R32F, mask[b * T + t]
layout(binding = 2) writeonly buffer Out { vec4 out_v[]; };  // [B, C]

layout(push_constant) uniform Push {  // kernels::MaskedMeanPush
  uint B, T, C;
  uint sb, st;  // floats, multiples of 4
} pc;

void main() {
  const uint g = vmp_global_index(), cq = pc.C >> 2;
  if (g >= pc.B * cq) return;
  const uint b = g / cq, q = g % cq, T = pc.T, st = pc.st >> 2;
  const int base = int((b * pc.sb) >> 2) + int(q);
  vec4 sum = vec4(0.0);
  float count = 0.0;
  for (uint t = 0u; t < T; ++t) {
    if (texelFetch(mask_tex, int(b * T + t)).x > 0.5) {
      sum += texelFetch(x_tex, base + int(t * st));
      count += 1.0;
    }
  }
  out_v[g] = sum / count;
}
