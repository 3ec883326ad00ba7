// SPDX-License-Identifier: MIT
// SMPL linear blend skinning (docs/MODEL.md §1.2 step 6), one (frame, vertex) per invocation:
// T = sum_j w[v, j] A[f, j]; verts = T [v_posed; 1] + root translation.
#version 450
#include "common.glsl"

layout(binding = 0) readonly buffer Posed { float vp[]; };    // [F, ldv], 3v+k
layout(binding = 1) uniform samplerBuffer w_tex;             // [V, 24] RGBA32F: 6 texels per vertex
layout(binding = 2) uniform samplerBuffer a_tex;             // [F, 24, 12] RGBA32F: 3 texels per joint
layout(binding = 3) readonly buffer Trans { float tr[]; };    // [F, 3]
layout(binding = 4) writeonly buffer Verts { float verts[]; };  // [F, V*3]

layout(push_constant) uniform Push {  // kernels::SmplSkinPush
  uint frames, V, ldv;
} pc;

void main() {
  const uint g = vmp_global_index();
  if (g >= pc.frames * pc.V) return;
  const uint v = g % pc.V, f = g / pc.V;
  vec4 r0 = vec4(0.0), r1 = vec4(0.0), r2 = vec4(0.0);
  for (uint q = 0u; q < 6u; ++q) {
    const vec4 w = texelFetch(w_tex, int(v * 6u + q));
    for (uint k = 0u; k < 4u; ++k) {
      const int a = int((f * 24u + q * 4u + k) * 3u);
      r0 += w[k] * texelFetch(a_tex, a);
      r1 += w[k] * texelFetch(a_tex, a + 1);
      r2 += w[k] * texelFetch(a_tex, a + 2);
    }
  }
  const uint b = f * pc.ldv + 3u * v;
  const vec4 p = vec4(vp[b], vp[b + 1u], vp[b + 2u], 1.0);
  const uint o = (f * pc.V + v) * 3u;
  verts[o] = dot(r0, p) + tr[3u * f];
  verts[o + 1u] = dot(r1, p) + tr[3u * f + 1u];
  verts[o + 2u] = dot(r2, p) + tr[3u * f + 2u];
}
