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

void main() {
  const uint r = vmp_global_index();
  if (r >= pc.rows) return;
  const uint L = pc.L, quads = (pc.L + 3u) >> 2;
  const int base = int((r * pc.ld) >> 2);
  const int mbase = int(((r / pc.rows_per_batch) * pc.ldm) >> 2);
  const bool masked = pc.has_mask != 0u;
  const float scale = pc.scale;
  const float neg_inf = uintBitsToFloat(0xff800000u);

  // Lanes that take part: j < L and not masked.
  float mx = neg_inf;
  bool any_nan = false;
  for (uint q = 0u; q < quads; ++q) {
    const vec4 x = texelFetch(x_tex, base + int(q)) * scale;
    const bvec4 keep = masked ? lessThanEqual(texelFetch(mask_tex, mbase + int(q)), vec4(0.5))
                              : bvec4(true);
    for (uint i = 0u; i < 4u; ++i) {
      if (q * 4u + i < L && keep[i]) {
        any_nan = any_nan || isnan(x[i]);
        mx = max(mx, x[i]);
      }
    }
  }
  float sum = 0.0;
  for (uint q = 0u; q < quads; ++q) {
    const vec4 x = texelFetch(x_tex, base + int(q)) * scale;
    const bvec4 keep = masked ? lessThanEqual(texelFetch(mask_tex, mbase + int(q)), vec4(0.5))
                              : bvec4(true);
    for (uint i = 0u; i < 4u; ++i)
      if (q * 4u + i < L && keep[i]) sum += exp(x[i] - mx);
  }
  // All keys masked (mx = -inf, sum = 0), a NaN logit, or +inf (exp(inf - inf) is NaN): the whole
  // row is NaN, as torch.softmax gives.
  const bool row_nan = any_nan || !(sum > 0.0);
  const float nan = uintBitsToFloat(0x7fc00000u);
  const float inv = 1.0 / sum;
  for (uint q = 0u; q < quads; ++q) {
    const vec4 x = texelFetch(x_tex, base + int(q)) * scale;
    const bvec4 keep = masked ? lessThanEqual(texelFetch(mask_tex, mbase + int(q)), vec4(0.5))
                              : bvec4(true);
    vec4 p = vec4(0.0);
    for (uint i = 0u; i < 4u; ++i)
      if (q * 4u + i < L) p[i] = row_nan ? nan : (keep[i] ? exp(x[i] - mx) * inv : 0.0);
    out_v[base + int(q)] = p;
  }
  for (uint q = quads; q < (pc.ld >> 2); ++q) out_v[base + int(q)] = vec4(0.0);
}
