// SPDX-License-Identifier: MIT
// SMPL forward kinematics, one frame per invocation (docs/MODEL.md §1.2 steps 4-5): the 24-joint
// chain G_i = G_parent(i) [R_i | J_i - J_parent(i)], the posed joints (+ root translation), the skinning
// transforms A_i = [R^g_i | t^g_i - R^g_i J_i] (3x4, row-major) and the pose feature (R_i - I, i >= 1).
#version 450
#include "common.glsl"

layout(binding = 0) readonly buffer Rot { float R[]; };        // [F, 24, 9]
layout(binding = 1) readonly buffer Rest { float Jr[]; };      // [F, ldj], rest joints 3j+k
layout(binding = 2) readonly buffer Parents { uint parent[]; };  // [24], root = 0xFFFFFFFF
layout(binding = 3) readonly buffer Trans { float tr[]; };     // [F, 3]
layout(binding = 4) writeonly buffer Joints { float joints[]; };  // [F, 72]
layout(binding = 5) writeonly buffer Xf { float A[]; };        // [F, 24, 12]
layout(binding = 6) writeonly buffer Feat { float feat[]; };   // [F, ldf], 207 used
layout(binding = 7) buffer Chain { float G[]; };               // scratch [F, 24, 12]: [R^g | t^g] rows

layout(push_constant) uniform Push {  // kernels::SmplFkPush
  uint frames, ldj, ldf;
} pc;

mat3 rows_to_mat(float a, float b, float c, float d, float e, float f, float g, float h, float i) {
  return transpose(mat3(a, b, c, d, e, f, g, h, i));  // GLSL matrices are column-major
}

void main() {
  const uint f = vmp_global_index();
  if (f >= pc.frames) return;
  const vec3 t = vec3(tr[3u * f], tr[3u * f + 1u], tr[3u * f + 2u]);
  // The chain's G lives in a scratch buffer, not in a local mat3[24]: a dynamically indexed local
  // array made lavapipe's JIT take 20 s for this shader. The loop stays rolled for the same reason.
  [[dont_unroll]] for (uint i = 0u; i < 24u; ++i) {
    const uint r0 = (f * 24u + i) * 9u;
    const mat3 Ri = rows_to_mat(R[r0], R[r0 + 1u], R[r0 + 2u], R[r0 + 3u], R[r0 + 4u], R[r0 + 5u], R[r0 + 6u],
                                R[r0 + 7u], R[r0 + 8u]);
    const uint jb = f * pc.ldj + 3u * i;
    const vec3 Ji = vec3(Jr[jb], Jr[jb + 1u], Jr[jb + 2u]);
    const uint p = parent[i];
    mat3 GRi = Ri;
    vec3 Gti = Ji;
    if (i != 0u && p < 24u) {
      const uint g = (f * 24u + p) * 12u;
      const mat3 GRp = rows_to_mat(G[g], G[g + 1u], G[g + 2u], G[g + 4u], G[g + 5u], G[g + 6u], G[g + 8u], G[g + 9u],
                                   G[g + 10u]);
      const vec3 Gtp = vec3(G[g + 3u], G[g + 7u], G[g + 11u]);
      const uint pb = f * pc.ldj + 3u * p;
      GRi = GRp * Ri;
      Gti = GRp * (Ji - vec3(Jr[pb], Jr[pb + 1u], Jr[pb + 2u])) + Gtp;
    }
    const vec3 ta = Gti - GRi * Ji;
    const uint a0 = (f * 24u + i) * 12u;
    for (uint r = 0u; r < 3u; ++r) {  // row r of [R | t]
      G[a0 + 4u * r] = GRi[0][r];
      G[a0 + 4u * r + 1u] = GRi[1][r];
      G[a0 + 4u * r + 2u] = GRi[2][r];
      G[a0 + 4u * r + 3u] = Gti[r];
      A[a0 + 4u * r] = GRi[0][r];
      A[a0 + 4u * r + 1u] = GRi[1][r];
      A[a0 + 4u * r + 2u] = GRi[2][r];
      A[a0 + 4u * r + 3u] = ta[r];
    }
    const vec3 pj = Gti + t;
    joints[f * 72u + 3u * i] = pj.x;
    joints[f * 72u + 3u * i + 1u] = pj.y;
    joints[f * 72u + 3u * i + 2u] = pj.z;
    if (i >= 1u)
      for (uint e = 0u; e < 9u; ++e) feat[f * pc.ldf + 9u * (i - 1u) + e] = R[r0 + e] - ((e % 4u) == 0u ? 1.0 : 0.0);
  }
}
