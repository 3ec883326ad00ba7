// SPDX-License-Identifier: MIT
// Layout changes at a graph's edges: NCHW (PyTorch) <-> NHWC4 (vmp's activations, channels padded to
// 4 with zeros). One output float per invocation.
#version 450
#include "common.glsl"

layout(binding = 0) uniform samplerBuffer x_tex;  // R32F
layout(binding = 1) writeonly buffer Out { float out_s[]; };

layout(push_constant) uniform Push {  // kernels::LayoutPush
  uint N, C, H, W, Cp;
  uint to_nhwc4;  // 1: NCHW -> NHWC4, 0: NHWC4 -> NCHW
} pc;

void main() {
  const uint g = vmp_global_index();
  const uint hw = pc.H * pc.W;
  if (pc.to_nhwc4 != 0u) {
    if (g >= pc.N * hw * pc.Cp) return;
    const uint c = g % pc.Cp, pix = (g / pc.Cp) % hw, n = g / (pc.Cp * hw);
    out_s[g] = c < pc.C ? texelFetch(x_tex, int((n * pc.C + c) * hw + pix)).x : 0.0;
  } else {
    if (g >= pc.N * pc.C * hw) return;
    const uint pix = g % hw, c = (g / hw) % pc.C, n = g / (hw * pc.C);
    out_s[g] = texelFetch(x_tex, int((n * hw + pix) * pc.Cp + c)).x;
  }
}
