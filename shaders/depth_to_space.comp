// SPDX-License-Identifier: MIT
// TFLite's DEPTH_TO_SPACE on NHWC4 (TensorFlow's order, "DCR"):
//   out[n, y*b + i, x*b + j, c] = in[n, y, x, (i*b + j)*C + c]
// The person detector's upsampling. One invocation per output channel quad; its four channels are
// read from wherever they sit in the input's quads (C need not be a multiple of 4).
#version 450
#include "common.glsl"

layout(binding = 0) uniform samplerBuffer x_tex;  // [N, H, W, round_up4(C*b*b)]
layout(binding = 1) writeonly buffer Out { vec4 out_v[]; };  // [N, H*b, W*b, round_up4(C)]

layout(push_constant) uniform Push {  // kernels::DepthToSpacePush
  uint N, H, W, C, b, cq_in, cq_out;
} pc;

void main() {
  const uint g = vmp_global_index(), Wo = pc.W * pc.b, Ho = pc.H * pc.b;
  if (g >= pc.N * Ho * Wo * pc.cq_out) return;
  const uint q = g % pc.cq_out, pix = g / pc.cq_out, ox = pix % Wo, oy = (pix / Wo) % Ho, n = pix / (Wo * Ho);
  const uint i = oy % pc.b, j = ox % pc.b;
  const int base = int((n * pc.H + oy / pc.b) * pc.W + ox / pc.b) * int(pc.cq_in);
  const uint first = (i * pc.b + j) * pc.C;
  vec4 v = vec4(0.0);
  for (uint k = 0u; k < 4u; ++k) {
    const uint c = q * 4u + k;
    if (c < pc.C) v[k] = texelFetch(x_tex, base + int((first + c) / 4u))[(first + c) % 4u];
  }
  out_v[g] = v;
}
