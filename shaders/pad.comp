// SPDX-License-Identifier: MIT
// Zero padding of NHWC4 tensors, as TFLite's PAD: rows, columns and channels before and after.
// BlazePose heavy's skip connections grow the channel count this way (channels appended), and a
// PAD that is not folded into a convolution lands here. One invocation per output channel quad;
// each of its four channels is read from wherever the shift puts it in the input's quads.
#version 450
#include "common.glsl"

layout(binding = 0) uniform samplerBuffer x_tex;  // [N, H, W, round_up4(C)]
layout(binding = 1) writeonly buffer Out { vec4 out_v[]; };  // [N, Ho, Wo, round_up4(Co)]

layout(push_constant) uniform Push {  // kernels::PadPush
  uint N, H, W, C, cq_in;
  uint Ho, Wo, Co, cq_out;
  uint top, left, front;  // rows, columns and channels added before
} pc;

void main() {
  const uint g = vmp_global_index(), cq = pc.cq_out;
  if (g >= pc.N * pc.Ho * pc.Wo * cq) return;
  const uint q = g % cq, pix = g / cq, ox = pix % pc.Wo, oy = (pix / pc.Wo) % pc.Ho, n = pix / (pc.Wo * pc.Ho);
  vec4 v = vec4(0.0);
  const int iy = int(oy) - int(pc.top), ix = int(ox) - int(pc.left);
  if (iy >= 0 && iy < int(pc.H) && ix >= 0 && ix < int(pc.W)) {
    const int base = int((n * pc.H + uint(iy)) * pc.W + uint(ix)) * int(pc.cq_in);
    for (uint k = 0u; k < 4u; ++k) {
      const int ci = int(q * 4u + k) - int(pc.front);
      if (ci >= 0 && ci < int(pc.C) && q * 4u + k < pc.Co) v[k] = texelFetch(x_tex, base + ci / 4)[ci % 4];
    }
  }
  out_v[g] = v;
}
