// SPDX-License-Identifier: MIT
// Extra joints regressed from the skinned mesh (e.g. the 14 LSP evaluation joints):
// out[f, e, k] = sum_v R[e, v] * verts[f, v, k]. One (frame, joint, axis) per invocation.
#version 450
#include "common.glsl"

layout(binding = 0) readonly buffer Reg { float R[]; };       // [E, V]
layout(binding = 1) readonly buffer Verts { float verts[]; };  // [F, V, 3]
layout(binding = 2) writeonly buffer Out { float outj[]; };    // [F, E, 3]

layout(push_constant) uniform Push {  // kernels::SmplRegressPush
  uint frames, E, V;
} pc;

void main() {
  const uint g = vmp_global_index();
  if (g >= pc.frames * pc.E * 3u) return;
  const uint k = g % 3u, e = (g / 3u) % pc.E, f = g / (3u * pc.E);
  float s = 0.0;
  for (uint v = 0u; v < pc.V; ++v) s += R[e * pc.V + v] * verts[(f * pc.V + v) * 3u + k];
  outj[g] = s;
}
