// SPDX-License-Identifier: MIT
// Portable GEMM with the same interface as gemm.comp (bindings, push constants), for
// devices without subgroup shuffles or with a subgroup size gemm.comp has no variant for: one output
// element per invocation, k in texel quads.
#version 450
#include "common.glsl"

layout(binding = 0) uniform samplerBuffer a_tex;
layout(binding = 1) uniform samplerBuffer b_tex;
layout(binding = 2) uniform samplerBuffer bias_tex;
layout(binding = 3) uniform samplerBuffer r_tex;
layout(binding = 4) writeonly buffer CS { float c_s[]; };

layout(push_constant) uniform Push {  // kernels::GemmPush
  uint M, N, K;
  uint lda, ldb, ldc;
  uint batch1, batch2;
  uint sa0, sa1, sa2;
  uint sb0, sb1, sb2;
  uint sc0, sc1, sc2;
  uint a_off, b_off, c_off;
  float alpha, slope, gain;
  uint wn;     // unused here
  uint act;    // VMP_ACT_*
  uint flags;  // 1: bias, 2: residual, 4: B is [K, N]
} pc;

float component(vec4 v, uint i) { return i == 0u ? v.x : i == 1u ? v.y : i == 2u ? v.z : v.w; }

void main() {
  const uint n = gl_GlobalInvocationID.x, m = gl_GlobalInvocationID.y;
  if (n >= pc.N || m >= pc.M) return;
  const uint z = gl_WorkGroupID.z;
  const uint z2 = z % pc.batch2, z1 = (z / pc.batch2) % pc.batch1, z0 = z / (pc.batch2 * pc.batch1);
  const uint a_base = pc.a_off + z0 * pc.sa0 + z1 * pc.sa1 + z2 * pc.sa2;
  const uint b_base = pc.b_off + z0 * pc.sb0 + z1 * pc.sb1 + z2 * pc.sb2;
  const uint c_base = pc.c_off + z0 * pc.sc0 + z1 * pc.sc1 + z2 * pc.sc2;
  float sum = 0.0;
  for (uint k = 0u; k < pc.K; k += 4u) {
    const uint valid = min(4u, pc.K - k);
    const bvec4 kmask = greaterThan(uvec4(valid), uvec4(0u, 1u, 2u, 3u));  // select: NaN * 0 is NaN
    const vec4 a = mix(vec4(0.0), texelFetch(a_tex, int((a_base + m * pc.lda + k) >> 2)), kmask);
    vec4 b;
    if ((pc.flags & 4u) == 0u) {
      b = mix(vec4(0.0), texelFetch(b_tex, int((b_base + n * pc.ldb + k) >> 2)), kmask);
    } else {
      for (uint q = 0u; q < 4u; ++q)
        b[q] = q < valid ? component(texelFetch(b_tex, int((b_base + (k + q) * pc.ldb + n) >> 2)), n & 3u) : 0.0;
    }
    sum += dot(a, b);
  }
  vec4 v = vec4(pc.alpha * sum, 0.0, 0.0, 0.0);
  if ((pc.flags & 1u) != 0u) v.x += component(texelFetch(bias_tex, int(n >> 2)), n & 3u);
  v = vmp_activate(v, pc.act, pc.slope, pc.gain);
  const uint at = c_base + m * pc.ldc + n;
  if ((pc.flags & 2u) != 0u) v.x += component(texelFetch(r_tex, int(at >> 2)), at & 3u);
  c_s[at] = v.x;
}
