// SPDX-License-Identifier: MIT
// The image input path: N frames of uint8 BGR (OpenCV's order, [N, H, W, 3] bytes) -> float NHWC4
// in RGB order, normalised with ImageNet's mean and std, the fourth channel zero.
#version 450
#include "common.glsl"

layout(binding = 0) readonly buffer Bytes { uint words[]; };  // the frames' bytes, 4 per word
layout(binding = 1) writeonly buffer Out { vec4 out_v[]; };

layout(push_constant) uniform Push {  // kernels::ImagePush
  uint pixels;  // N * H * W
} pc;

uint byte_at(uint i) { return (words[i >> 2] >> ((i & 3u) * 8u)) & 0xFFu; }

void main() {
  const uint p = vmp_global_index();
  if (p >= pc.pixels) return;
  const vec3 bgr = vec3(float(byte_at(p * 3u)), float(byte_at(p * 3u + 1u)), float(byte_at(p * 3u + 2u))) / 255.0;
  const vec3 mean = vec3(0.485, 0.456, 0.406), inv_std = 1.0 / vec3(0.229, 0.224, 0.225);
  out_v[p] = vec4((bgr.zyx - mean) * inv_std, 0.0);
}
