// SPDX-License-Identifier: MIT
// Adaptive average pooling on NHWC4 as torch.nn.AdaptiveAvgPool2d: output cell (i, j) averages rows
// floor(i*H/Ho) .. ceil((i+1)*H/Ho) - 1 and the same for columns. Ho = Wo = 1 is global pooling.
#version 450
#include "common.glsl"

layout(binding = 0) uniform samplerBuffer x_tex;  // [N, H, W, Cp]
layout(binding = 1) writeonly buffer Out { vec4 out_v[]; };  // [N, Ho, Wo, Cp]

layout(push_constant) uniform Push {  // kernels::AvgPoolPush
  uint N, H, W, cq, Ho, Wo;
} pc;

void main() {
  const uint g = vmp_global_index(), cq = pc.cq;
  if (g >= pc.N * pc.Ho * pc.Wo * cq) return;
  const uint q = g % cq, cell = g / cq, j = cell % pc.Wo, i = (cell / pc.Wo) % pc.Ho, n = cell / (pc.Wo * pc.Ho);
  const uint y0 = (i * pc.H) / pc.Ho, y1 = ((i + 1u) * pc.H + pc.Ho - 1u) / pc.Ho;
  const uint x0 = (j * pc.W) / pc.Wo, x1 = ((j + 1u) * pc.W + pc.Wo - 1u) / pc.Wo;
  vec4 sum = vec4(0.0);
  for (uint y = y0; y < y1; ++y)
    for (uint x = x0; x < x1; ++x) sum += texelFetch(x_tex, int(((n * pc.H + y) * pc.W + x) * cq + q));
  out_v[g] = sum / float((y1 - y0) * (x1 - x0));
}
