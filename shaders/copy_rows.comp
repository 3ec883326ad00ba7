// SPDX-License-Identifier: MIT
// Strided copy of rows of C floats: dst[dst_off + b*dsb + t*dst + c] = src[src_off + b*ssb + t*sst + c]
// for b < B, t < T, c < C. With ssb = 0 it broadcasts one row set to every sample (learned tokens);
// with swapped strides it transposes [B, T, C] <-> [T, B, C]; two calls concatenate along T.
#version 450
#include "common.glsl"

layout(binding = 0) uniform samplerBuffer src_tex;
layout(binding = 1) writeonly buffer Out { vec4 dst_v[]; };

layout(push_constant) uniform Push {  // kernels::CopyRowsPush
  uint B, T, C;
  uint src_off, ssb, sst;  // floats, multiples of 4
  uint dst_off, dsb, dst;
} pc;

void main() {
  const uint g = vmp_global_index(), cq = pc.C >> 2;
  if (g >= pc.B * pc.T * cq) return;
  const uint q = g % cq, row = g / cq, t = row % pc.T, b = row / pc.T;
  const uint s = (pc.src_off + b * pc.ssb + t * pc.sst) >> 2, d = (pc.dst_off + b * pc.dsb + t * pc.dst) >> 2;
  dst_v[d + q] = texelFetch(src_tex, int(s + q));
}
