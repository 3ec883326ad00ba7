// SPDX-License-Identifier: MIT
// Row softmax with an optional key-padding mask, in place or not: out[r, j] = softmax_j(x[r, j])
// over j < L, ignoring keys the mask marks (mask[b, j] > 0.5, b = r / rows_per_batch, PyTorch's
// key_padding_mask True). Max-subtracted, so large logits do not overflow. A row whose keys are all
// masked comes out NaN, as in PyTorch. Columns L..ld-1 are written as 0. One invocation per row.
#version 450
#include "common.glsl"

layout(binding = 0) uniform samplerBuffer x_tex;     // RGBA32F, rows of stride ld
layout(binding = 1) uniform samplerBuffer mask_tex;  // RGBA32F, rows of stride ldm
layout(binding = 2) writeonly buffer Out { vec4 out_v[]; };

layout(push_constant) uniform Push {  // kernels::SoftmaxPush
  uint rows;
  uint L;
  uint ld;               // multiple of 4
  uint rows_per_batch;
  uint ldm;              // multiple of 4
  uint has_mask;
  float scale;           // applied to x before the softmax
} pc;

bvec4 both(bvec4 a, bvec4 b) { return notEqual(uvec4(a) & uvec4(b), uvec4(0u)); }
bvec4 either(bvec4 a, bvec4 b) { return notEqual(uvec4(a) | uvec4(b), uvec4(0u)); }

// Whole quads at a time: lavapipe runs both sides of every branch, so per-component conditions and a
// runtime mask test would cost as much as the taken path (common.glsl). has_mask is also fixed per
// pipeline (specialization constant 1, vmp_flags).
void main() {
  const uint r = vmp_global_index();
  if (r >= pc.rows) return;
  const uint L = pc.L, quads = (pc.L + 3u) >> 2;
  const int base = int((r * pc.ld) >> 2);
  const int mbase = int(((r / pc.rows_per_batch) * pc.ldm) >> 2);
  const bool masked = vmp_flags(pc.has_mask) != 0u;
  const float scale = pc.scale;
  const vec4 neg_inf = vec4(uintBitsToFloat(0xff800000u));

  // The lanes that take part in quad q: j < L and not masked.
  #define KEEP(q) both(lessThan(uvec4((q) * 4u) + uvec4(0u, 1u, 2u, 3u), uvec4(L)), \
                       masked ? lessThanEqual(texelFetch(mask_tex, mbase + int(q)), vec4(0.5)) : bvec4(true))
  vec4 mx4 = neg_inf;
  bvec4 nan4 = bvec4(false);
  for (uint q = 0u; q < quads; ++q) {
    const vec4 x = texelFetch(x_tex, base + int(q)) * scale;
    const bvec4 keep = KEEP(q);
    nan4 = either(nan4, both(keep, isnan(x)));
    mx4 = max(mx4, mix(neg_inf, x, keep));
  }
  const float mx = max(max(mx4.x, mx4.y), max(mx4.z, mx4.w));
  vec4 sum4 = vec4(0.0);
  for (uint q = 0u; q < quads; ++q) {
    const vec4 x = texelFetch(x_tex, base + int(q)) * scale;
    sum4 += mix(vec4(0.0), exp(x - mx), KEEP(q));
  }
  const float sum = sum4.x + sum4.y + sum4.z + sum4.w;
  // All keys masked (mx = -inf, sum = 0), a NaN logit, or +inf (exp(inf - inf) is NaN): the whole
  // row is NaN, as torch.softmax gives.
  const bool row_nan = any(nan4) || !(sum > 0.0);
  const vec4 nan = vec4(uintBitsToFloat(0x7fc00000u));
  const float inv = 1.0 / sum;
  for (uint q = 0u; q < quads; ++q) {
    const vec4 x = texelFetch(x_tex, base + int(q)) * scale;
    const bvec4 real = lessThan(uvec4(q * 4u) + uvec4(0u, 1u, 2u, 3u), uvec4(L));
    const vec4 p = mix(vec4(0.0), exp(x - mx) * inv, KEEP(q));
    out_v[base + int(q)] = mix(vec4(0.0), row_nan ? nan : p, real);
  }
  #undef KEEP
  for (uint q = quads; q < (pc.ld >> 2); ++q) out_v[base + int(q)] = vec4(0.0);
}
