// SPDX-License-Identifier: MIT
// Arithmetic ceiling: 16 independent multiply-add chains per invocation, 4 steps per loop trip
// (64 mul+add per trip), which saturates lavapipe's 8-lane code without spilling (docs/LAVAPIPE.md §2).
// Each invocation writes the sum of its chains so nothing can be optimised away.
#version 450
#include "common.glsl"

layout(binding = 0) writeonly buffer Out { float result[]; };

layout(push_constant) uniform Push {  // bench FmaPush in bench/ceiling.cpp
  uint invocations;
  uint iterations;
  float m;
  float c;
} pc;

void main() {
  const uint gid = vmp_global_index();
  if (gid >= pc.invocations) return;
  float a[16];
  [[unroll]] for (int j = 0; j < 16; ++j) a[j] = float(gid % 7u) * 0.125 + float(j);
  const float m = pc.m, c = pc.c;
  for (uint it = 0u; it < pc.iterations; ++it) {
    [[unroll]] for (int u = 0; u < 4; ++u) {
      [[unroll]] for (int j = 0; j < 16; ++j) a[j] = a[j] * m + c;
    }
  }
  float s = 0.0;
  [[unroll]] for (int j = 0; j < 16; ++j) s += a[j];
  result[gid] = s;
}
