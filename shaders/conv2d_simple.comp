// SPDX-License-Identifier: MIT
// Portable 2-D convolution with conv2d.comp's interface, for devices without subgroup shuffles or
// with a subgroup size conv2d.comp has no variant for: one output element per invocation.
#version 450
#include "common.glsl"

layout(binding = 0) uniform samplerBuffer x_tex;
layout(binding = 1) uniform samplerBuffer w_tex;
layout(binding = 2) uniform samplerBuffer bias_tex;
layout(binding = 3) uniform samplerBuffer r_tex;
layout(binding = 4) writeonly buffer OS { float o_s[]; };

layout(push_constant) uniform Push {  // kernels::Conv2dPush
  uint N, H, W, Cp, Cin;
  uint Ho, Wo, Cout, ldb;
  uint KH, KW, stride, pad;
  uint wn, act, flags;
  float slope, gain;
} pc;

float component(vec4 v, uint i) { return i == 0u ? v.x : i == 1u ? v.y : i == 2u ? v.z : v.w; }

void main() {
  const uint co = gl_GlobalInvocationID.x, m = gl_WorkGroupID.y;
  const uint M = pc.N * pc.Ho * pc.Wo;
  if (co >= pc.ldb || m >= M) return;
  if (co >= pc.Cout) {  // the last quad's padding channels are written as zero, as conv2d.comp does
    o_s[m * pc.ldb + co] = 0.0;
    return;
  }
  const uint ox = m % pc.Wo, oy = (m / pc.Wo) % pc.Ho, n = m / (pc.Wo * pc.Ho);
  const uint cq = pc.Cp >> 2;
  float sum = 0.0;
  for (uint ky = 0u; ky < pc.KH; ++ky)
    for (uint kx = 0u; kx < pc.KW; ++kx) {
      const int iy = int(oy * pc.stride + ky) - int(pc.pad), ix = int(ox * pc.stride + kx) - int(pc.pad);
      if (iy < 0 || iy >= int(pc.H) || ix < 0 || ix >= int(pc.W)) continue;
      const int pix = ((int(n * pc.H) + iy) * int(pc.W) + ix) * int(cq);
      for (uint c = 0u; c < pc.Cin; ++c) {
        const float xv = component(texelFetch(x_tex, pix + int(c >> 2)), c & 3u);
        const uint k = (ky * pc.KW + kx) * pc.Cp + c;
        sum += xv * component(texelFetch(w_tex, int((k * pc.ldb + co) >> 2)), co & 3u);
      }
    }
  vec4 v = vec4(sum, 0.0, 0.0, 0.0);
  if ((pc.flags & 1u) != 0u) v.x += component(texelFetch(bias_tex, int(co >> 2)), co & 3u);
  const uint at = m * pc.ldb + co;
  const float res = (pc.flags & 2u) != 0u ? component(texelFetch(r_tex, int(at >> 2)), at & 3u) : 0.0;
  if ((pc.flags & 4u) != 0u) {
    v = vmp_activate(v + vec4(res, 0.0, 0.0, 0.0), pc.act, pc.slope, pc.gain);
  } else {
    v = vmp_activate(v, pc.act, pc.slope, pc.gain);
    v.x += res;
  }
  o_s[at] = v.x;
}
