// SPDX-License-Identifier: MIT
// Per-token normalisation over C channels, one subgroup per row, with an optional residual added
// first (post-norm blocks: LN(x + r)); residual row row / residual_repeat, so that one row of it can
// be added to every token of a sample (a cross-attention to one memory token). Modes (kernels::NormMode):
//   0 affine:  y = xhat * gamma[c] + beta[c]
//   1 plain:   y = xhat                                  (LayerNorm without affine)
//   2 adain:   y = xhat * (1 + gamma[s, c]) + beta[s, c], s = row / rows_per_sample
//   3 rms:     y = x * rsqrt(mean(x^2) + eps)             (StyleGAN's normalize_2nd_moment)
// xhat = (x - mean) / sqrt(var + eps), biased variance, as torch.nn.LayerNorm.
#version 450
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#include "common.glsl"

layout(binding = 0) uniform samplerBuffer x_tex;    // rows of stride ldx
layout(binding = 1) uniform samplerBuffer r_tex;    // residual, rows of stride ldx, one per residual_repeat rows of x
layout(binding = 2) uniform samplerBuffer gamma_tex;
layout(binding = 3) uniform samplerBuffer beta_tex;
layout(binding = 4) writeonly buffer Out { vec4 out_v[]; };

layout(push_constant) uniform Push {  // kernels::LayerNormPush
  uint rows, C, ldx, ldo;
  uint mode, has_res;
  float eps;
  uint rows_per_sample;
  uint gamma_off, beta_off, mod_ld;  // gamma of sample s at gamma_off + s * mod_ld (mod_ld 0: shared)
  uint residual_repeat;
} pc;

vec4 load(int xq, int rq, bool res) {
  vec4 v = texelFetch(x_tex, xq);
  if (res) v += texelFetch(r_tex, rq);
  return v;
}

void main() {
  const uint rows = pc.rows;
  const uint row = vmp_group_index() * gl_NumSubgroups + gl_SubgroupID;
  if (row >= rows) return;  // whole subgroups: the reductions below need every lane
  const uint quads = pc.C >> 2, lane = gl_SubgroupInvocationID, step = gl_SubgroupSize;
  const int xb = int((row * pc.ldx) >> 2);
  const int rb = int(((row / pc.residual_repeat) * pc.ldx) >> 2);
  const int ob = int((row * pc.ldo) >> 2);
  // Mode and residual fixed per pipeline (spec constant 1: mode | 4 if residual; common.glsl,
  // vmp_flags): lavapipe would otherwise fetch the residual and both modes' gamma and beta for every
  // element whichever was asked for.
  const uint flags = vmp_flags(pc.mode | (pc.has_res << 2u));
  const bool res = (flags & 4u) != 0u;
  const uint mode = flags & 3u;
  const float inv_c = 1.0 / float(pc.C);

  float mean = 0.0;
  if (mode != 3u) {
    float s = 0.0;
    for (uint q = lane; q < quads; q += step) {
      const vec4 v = load(xb + int(q), rb + int(q), res);
      s += (v.x + v.y) + (v.z + v.w);
    }
    mean = subgroupAdd(s) * inv_c;
  }
  float ss = 0.0;
  for (uint q = lane; q < quads; q += step) {
    const vec4 d = load(xb + int(q), rb + int(q), res) - mean;
    ss += dot(d, d);
  }
  const float rstd = inversesqrt(subgroupAdd(ss) * inv_c + pc.eps);

  const uint s_idx = row / pc.rows_per_sample;
  const int gb = int((pc.gamma_off + s_idx * pc.mod_ld) >> 2);
  const int bb = int((pc.beta_off + s_idx * pc.mod_ld) >> 2);
  for (uint q = lane; q < quads; q += step) {
    vec4 y = (load(xb + int(q), rb + int(q), res) - mean) * rstd;
    if (mode == 0u) y = y * texelFetch(gamma_tex, gb + int(q)) + texelFetch(beta_tex, bb + int(q));
    if (mode == 2u) y = y * (1.0 + texelFetch(gamma_tex, gb + int(q))) + texelFetch(beta_tex, bb + int(q));
    out_v[ob + int(q)] = y;
  }
}
