// SPDX-License-Identifier: MIT
#include "vmp/math/rotations.h"

#include <algorithm>
#include <cmath>

#include "vmp/math/geometry.h"

namespace vmp::rot {

using geo::Mat;
using geo::Vec;

namespace {
// As pytorch3d's F.normalize: a length below 1e-12 divides by 1e-12 (no NaN for a zero vector).
Vec normalize(const Vec& v) { return v / std::max(glm::length(v), 1e-12); }
}  // namespace

void rot6d_to_matrix(const float* d6, float* R) {
  // Gram-Schmidt on the two columns pytorch3d stores; they become the matrix's first two rows.
  const Vec b1 = normalize(geo::vec3(d6)), a2 = geo::vec3(d6 + 3);
  const Vec b2 = normalize(a2 - glm::dot(b1, a2) * b1);
  geo::to_rows(geo::rows(b1, b2, glm::cross(b1, b2)), R);
}

void matrix_to_rot6d(const float* R, float* d6) { std::copy(R, R + 6, d6); }

void axis_angle_to_matrix(const float* aa, float* R) {
  // As smplx's batch_rodrigues: the angle is that of aa + 1e-8, so a zero vector gives the identity.
  const Vec r = geo::vec3(aa);
  const double theta = glm::length(r + Vec(1e-8));
  const Vec u = r / theta;
  const Mat K = geo::rows({0, -u.z, u.y}, {u.z, 0, -u.x}, {-u.y, u.x, 0});  // K v = u x v
  geo::to_rows(Mat(1.0) + std::sin(theta) * K + (1 - std::cos(theta)) * (K * K), R);
}

void matrix_to_axis_angle(const float* R, float* aa) {
  const Mat m = geo::from_rows(R);  // m[c][r]: row r, column c
  const double theta = std::acos(std::clamp((m[0][0] + m[1][1] + m[2][2] - 1) / 2, -1.0, 1.0));
  const Vec w(m[1][2] - m[2][1], m[2][0] - m[0][2], m[0][1] - m[1][0]);  // 2 sin(theta) u
  const double s = glm::length(w);
  Vec out;
  if (theta < 1e-6) {  // near the identity the skew part is the rotation vector
    out = w / 2.0;
  } else if (M_PI - theta < 1e-3 || s < 1e-9) {
    // Near pi the axis comes from the symmetric part, R = 2uu^T - I: its largest diagonal entry
    // gives the best-conditioned component, the off-diagonal ones the others.
    Vec u(std::sqrt(std::max(0.0, (m[0][0] + 1) / 2)), std::sqrt(std::max(0.0, (m[1][1] + 1) / 2)),
          std::sqrt(std::max(0.0, (m[2][2] + 1) / 2)));
    const int k = u.x >= u.y && u.x >= u.z ? 0 : (u.y >= u.z ? 1 : 2);
    for (int i = 0; i < 3; ++i)
      if (i != k) u[i] = (m[i][k] + m[k][i]) / (4 * u[k]);
    if (w[k] < 0) u = -u;  // the axis's sign from the skew part (exactly at pi either sign is right)
    out = normalize(u) * theta;
  } else {
    out = w / s * theta;
  }
  for (int i = 0; i < 3; ++i) aa[i] = static_cast<float>(out[i]);
}

}  // namespace vmp::rot
