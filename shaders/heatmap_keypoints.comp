// SPDX-License-Identifier: MIT
// Heatmaps -> 2-D joints by soft-argmax (vmp/reference/model.py soft_argmax): joint j of frame f is the
// expected cell centre under softmax(beta * map) over the H x W cells, in crop coordinates [-1, 1]
// (cell (x, y) is at ((x + 0.5) / W * 2 - 1, (y + 0.5) / H * 2 - 1)). Maps are NHWC4 [F, H, W, J]; the
// output row of a frame is [F, ldo] with x, y side by side per joint; with RELATIVE (push flag) joints
// 1.. are given relative to joint 0 and joint 0 comes last (the lifter's input, model.KeypointVideoEncoder).
// One invocation per (frame, joint); a relative one also finds joint 0 (cheap: J is small, H*W a few hundred).
#version 450
#include "common.glsl"

layout(binding = 0) uniform samplerBuffer maps;  // R32F view of [F, H, W, Jp]
layout(binding = 1) writeonly buffer Out { float o[]; };

layout(push_constant) uniform Push {  // kernels::HeatmapKeypointsPush
  uint F, H, W, J, Jp, ldo, relative;
  float beta;
} pc;

vec2 soft_argmax(uint f, uint j) {
  const uint cells = pc.H * pc.W, W = pc.W, Jp = pc.Jp;
  const int base = int(f * cells * Jp + j);
  float peak = -3.402823466e38;
  for (uint c = 0u; c < cells; ++c) peak = max(peak, texelFetch(maps, base + int(c * Jp)).x);
  float total = 0.0;
  vec2 at = vec2(0.0);
  for (uint c = 0u; c < cells; ++c) {
    const float e = exp(pc.beta * (texelFetch(maps, base + int(c * Jp)).x - peak));
    total += e;
    at += e * vec2(float(c % W), float(c / W));
  }
  return (at / total + 0.5) / vec2(float(W), float(pc.H)) * 2.0 - 1.0;
}

void main() {
  const uint g = vmp_global_index(), J = pc.J;
  if (g >= pc.F * J) return;
  const uint f = g / J, j = g % J;
  vec2 p = soft_argmax(f, j);
  uint slot = j;
  if (pc.relative != 0u) {
    if (j == 0u) {
      slot = J - 1u;
    } else {
      p -= soft_argmax(f, 0u);
      slot = j - 1u;
    }
  }
  const uint at = f * pc.ldo + 2u * slot;
  o[at] = p.x;
  o[at + 1u] = p.y;
}
