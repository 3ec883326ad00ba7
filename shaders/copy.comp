// SPDX-License-Identifier: MIT
// dst = src over n floats, 16-byte texel loads and vec4 stores; also the shader-copy ceiling of vmp_bench.
#version 450
#include "common.glsl"

layout(binding = 0) uniform samplerBuffer src_tex;  // RGBA32F
layout(binding = 1) writeonly buffer DstV { vec4 dst_v[]; };
layout(binding = 1) writeonly buffer DstS { float dst_s[]; };

layout(push_constant) uniform Push {  // kernels::Copy::Push
  uint n;
} pc;

void main() {
  const uint q = vmp_global_index();
  const uint first = q * 4u;
  if (first >= pc.n) return;
  const vec4 v = texelFetch(src_tex, int(q));
  if (first + 4u <= pc.n) {
    dst_v[q] = v;
  } else {
    for (uint i = 0u; first + i < pc.n; ++i) dst_s[first + i] = v[i];
  }
}
