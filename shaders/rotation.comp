// SPDX-License-Identifier: MIT
// Rotation parameterisations -> row-major 3x3 matrices, one rotation per invocation.
//   mode 0: 6D in the pytorch3d/ACTOR convention (docs/MODEL.md §2 A): the two contiguous triples
//           are rows; b1 = normalize(a1), b2 = normalize(a2 - (b1.a2) b1), b3 = b1 x b2, R = [b1; b2; b3]
//           (normalize = v / max(|v|, 1e-12), as F.normalize).
//   mode 1: axis-angle as smplx's batch_rodrigues: theta = |r + 1e-8|, u = r / theta,
//           R = I + sin(theta) K + (1 - cos(theta)) K^2.
#version 450
#include "common.glsl"

layout(binding = 0) readonly buffer In { float x[]; };
layout(binding = 1) writeonly buffer Out { float r[]; };

layout(push_constant) uniform Push {  // kernels::RotationPush
  uint n, mode, in_stride;  // in_stride: floats between consecutive rotations (6 or 3, or more)
} pc;

vec3 normalize_eps(vec3 v) { return v / max(length(v), 1e-12); }

void main() {
  const uint i = vmp_global_index();
  if (i >= pc.n) return;
  const uint s = i * pc.in_stride;
  vec3 row0, row1, row2;
  if (pc.mode == 0u) {
    const vec3 a1 = vec3(x[s], x[s + 1u], x[s + 2u]), a2 = vec3(x[s + 3u], x[s + 4u], x[s + 5u]);
    row0 = normalize_eps(a1);
    row1 = normalize_eps(a2 - dot(row0, a2) * row0);
    row2 = cross(row0, row1);
  } else {
    const vec3 rv = vec3(x[s], x[s + 1u], x[s + 2u]);
    const float theta = length(rv + vec3(1e-8));
    const vec3 u = rv / theta;
    const float sn = sin(theta), cs = 1.0 - cos(theta);
    // K = [[0, -uz, uy], [uz, 0, -ux], [-uy, ux, 0]]; K^2 = u u^T - I
    row0 = vec3(1.0, 0.0, 0.0) + sn * vec3(0.0, -u.z, u.y) + cs * vec3(u.x * u.x - 1.0, u.x * u.y, u.x * u.z);
    row1 = vec3(0.0, 1.0, 0.0) + sn * vec3(u.z, 0.0, -u.x) + cs * vec3(u.y * u.x, u.y * u.y - 1.0, u.y * u.z);
    row2 = vec3(0.0, 0.0, 1.0) + sn * vec3(-u.y, u.x, 0.0) + cs * vec3(u.z * u.x, u.z * u.y, u.z * u.z - 1.0);
  }
  const uint o = i * 9u;
  r[o] = row0.x; r[o + 1u] = row0.y; r[o + 2u] = row0.z;
  r[o + 3u] = row1.x; r[o + 4u] = row1.y; r[o + 5u] = row1.z;
  r[o + 6u] = row2.x; r[o + 7u] = row2.y; r[o + 8u] = row2.z;
}
