// SPDX-License-Identifier: MIT
// Max pooling on NHWC4 as TFLite's MAX_POOL_2D: out[n, oy, ox, c] = max over the KH x KW window at
// (oy*s - pad, ox*s - pad) of x[n, y, x, c], taps outside the image left out (SAME pads with -inf,
// so padding never wins). One invocation per output pixel and channel quad.
#version 450
#include "common.glsl"

layout(binding = 0) uniform samplerBuffer x_tex;  // [N, H, W, Cp]
layout(binding = 1) writeonly buffer Out { vec4 out_v[]; };  // [N, Ho, Wo, Cp]

layout(push_constant) uniform Push {  // kernels::MaxPool2dPush
  uint N, H, W, cq, Ho, Wo, KH, KW, stride, pad;
} pc;

void main() {
  const uint g = vmp_global_index(), cq = pc.cq;
  if (g >= pc.N * pc.Ho * pc.Wo * cq) return;
  const uint q = g % cq, pix = g / cq, ox = pix % pc.Wo, oy = (pix / pc.Wo) % pc.Ho, n = pix / (pc.Wo * pc.Ho);
  vec4 m = vec4(-3.402823466e38);
  for (uint ky = 0u; ky < pc.KH; ++ky) {
    const int iy = int(oy * pc.stride + ky) - int(pc.pad);
    if (iy < 0 || iy >= int(pc.H)) continue;
    for (uint kx = 0u; kx < pc.KW; ++kx) {
      const int ix = int(ox * pc.stride + kx) - int(pc.pad);
      if (ix < 0 || ix >= int(pc.W)) continue;
      m = max(m, texelFetch(x_tex, int((n * pc.H + uint(iy)) * pc.W + uint(ix)) * int(cq) + int(q)));
    }
  }
  out_v[g] = m;
}
