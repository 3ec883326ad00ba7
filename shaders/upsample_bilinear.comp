// SPDX-License-Identifier: MIT
// Bilinear upsampling of NHWC4 [N, h, w, C] to [N, H, W, C] as torch.nn.functional.interpolate(mode="bilinear",
// align_corners=False) computes it: output pixel centre x maps to src = (x + 0.5) * w / W - 0.5, clamped at 0;
// the taps are floor(src) and the next one (clamped to the last column), weighted by the fraction. One output
// pixel per invocation, all its channel quads: the index arithmetic is paid once per pixel.
#version 450
#include "common.glsl"

layout(binding = 0) uniform samplerBuffer x_tex;  // [N, h, w, Cp]
layout(binding = 1) writeonly buffer Out { vec4 out_v[]; };

layout(push_constant) uniform Push {  // kernels::UpsampleBilinearPush
  uint N, h, w, H, W, cq;
} pc;

void main() {
  const uint pix = vmp_global_index(), H = pc.H, W = pc.W, h = pc.h, w = pc.w, cq = pc.cq;
  if (pix >= pc.N * H * W) return;
  const uint x = pix % W, y = (pix / W) % H, n = pix / (W * H);
  const float sx = max((float(x) + 0.5) * float(w) / float(W) - 0.5, 0.0);
  const float sy = max((float(y) + 0.5) * float(h) / float(H) - 0.5, 0.0);
  const uint x0 = min(uint(sx), w - 1u), y0 = min(uint(sy), h - 1u);
  const uint x1 = min(x0 + 1u, w - 1u), y1 = min(y0 + 1u, h - 1u);
  const float fx = sx - float(x0), fy = sy - float(y0);
  const int row0 = int((n * h + y0) * w), row1 = int((n * h + y1) * w);
  const int a = (row0 + int(x0)) * int(cq), b = (row0 + int(x1)) * int(cq);
  const int c = (row1 + int(x0)) * int(cq), d = (row1 + int(x1)) * int(cq);
  const int dst = int(pix * cq);
  for (uint q = 0u; q < cq; ++q) {
    const vec4 top = mix(texelFetch(x_tex, a + int(q)), texelFetch(x_tex, b + int(q)), fx);
    const vec4 bottom = mix(texelFetch(x_tex, c + int(q)), texelFetch(x_tex, d + int(q)), fx);
    out_v[dst + int(q)] = mix(top, bottom, fy);
  }
}
