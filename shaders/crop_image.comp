// SPDX-License-Identifier: MIT
// Crops of video frames for the landmark models: for crop n, output pixel (u, v) samples its frame at
//   x = m0 u + m1 v + m2,  y = m3 u + m4 v + m5   (pixel centres at integers, as OpenCV's warps)
// bilinearly, with the border replicated (the landmark model's rotated regions) or zero (the
// detector's letterbox); the value is byte / 255 * scale + offset ([0, 1] or [-1, 1]), BGR bytes in,
// RGB out, the fourth channel zero. The frames come as uint8 BGR rows packed four bytes to a word.
// One invocation per output pixel.
#version 450
#include "common.glsl"

layout(binding = 0) readonly buffer Frames { uint words[]; };  // [frames, words_per_frame]
layout(binding = 1) uniform samplerBuffer affine_tex;        // [N, 8]: m0..m5, frame index, unused
layout(binding = 2) writeonly buffer Out { vec4 out_v[]; };   // [N, S, S, 4]

layout(push_constant) uniform Push {  // kernels::CropImagePush
  uint N, S, width, height, words_per_frame, frames, replicate;
  float scale, offset;
} pc;

uint byte_at(uint i) { return (words[i >> 2] >> ((i & 3u) * 8u)) & 0xFFu; }

vec3 texel(uint base, int x, int y) {
  if (pc.replicate != 0u) {
    x = clamp(x, 0, int(pc.width) - 1);
    y = clamp(y, 0, int(pc.height) - 1);
  } else if (x < 0 || y < 0 || x >= int(pc.width) || y >= int(pc.height)) {
    return vec3(0.0);
  }
  const uint at = base + (uint(y) * pc.width + uint(x)) * 3u;
  return vec3(float(byte_at(at + 2u)), float(byte_at(at + 1u)), float(byte_at(at)));  // BGR -> RGB
}

void main() {
  const uint g = vmp_global_index(), S = pc.S;
  if (g >= pc.N * S * S) return;
  const uint u = g % S, v = (g / S) % S, n = g / (S * S);
  // Texel 0 holds m0..m3, texel 1 m4, m5, the frame, 0.
  const vec4 t0 = texelFetch(affine_tex, int(n * 2u)), t1 = texelFetch(affine_tex, int(n * 2u + 1u));
  const uint frame = uint(clamp(t1.z, 0.0, float(pc.frames - 1u)));
  const float x = t0.x * float(u) + t0.y * float(v) + t0.z;
  const float y = t0.w * float(u) + t1.x * float(v) + t1.y;
  const float fx = floor(x), fy = floor(y);
  const int x0 = int(fx), y0 = int(fy);
  const float ax = x - fx, ay = y - fy;
  const uint base = frame * pc.words_per_frame * 4u;
  const vec3 top = mix(texel(base, x0, y0), texel(base, x0 + 1, y0), ax);
  const vec3 bottom = mix(texel(base, x0, y0 + 1), texel(base, x0 + 1, y0 + 1), ax);
  out_v[g] = vec4(mix(top, bottom, ay) / 255.0 * pc.scale + pc.offset, 0.0);
}
