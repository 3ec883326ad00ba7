// SPDX-License-Identifier: MIT
#include <algorithm>
#include <cmath>

#include "kernels/rotation.h"

namespace kernels {
namespace {
void normalize(double* v) {
  const double n = std::max(std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]), 1e-12);
  for (int i = 0; i < 3; ++i) v[i] /= n;
}
}  // namespace

void rot6d_to_matrix(const float* d6, float* R) {
  double b1[3] = {d6[0], d6[1], d6[2]}, a2[3] = {d6[3], d6[4], d6[5]};
  normalize(b1);
  const double d = b1[0] * a2[0] + b1[1] * a2[1] + b1[2] * a2[2];
  double b2[3] = {a2[0] - d * b1[0], a2[1] - d * b1[1], a2[2] - d * b1[2]};
  normalize(b2);
  const double b3[3] = {b1[1] * b2[2] - b1[2] * b2[1], b1[2] * b2[0] - b1[0] * b2[2], b1[0] * b2[1] - b1[1] * b2[0]};
  for (int c = 0; c < 3; ++c) {
    R[c] = static_cast<float>(b1[c]);
    R[3 + c] = static_cast<float>(b2[c]);
    R[6 + c] = static_cast<float>(b3[c]);
  }
}

void axis_angle_to_matrix(const float* aa, float* R) {
  const double r[3] = {aa[0], aa[1], aa[2]};
  const double theta = std::sqrt((r[0] + 1e-8) * (r[0] + 1e-8) + (r[1] + 1e-8) * (r[1] + 1e-8) + (r[2] + 1e-8) * (r[2] + 1e-8));
  const double u[3] = {r[0] / theta, r[1] / theta, r[2] / theta};
  const double s = std::sin(theta), c = 1 - std::cos(theta);
  const double K[9] = {0, -u[2], u[1], u[2], 0, -u[0], -u[1], u[0], 0};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double k2 = 0;
      for (int k = 0; k < 3; ++k) k2 += K[3 * i + k] * K[3 * k + j];
      R[3 * i + j] = static_cast<float>((i == j ? 1.0 : 0.0) + s * K[3 * i + j] + c * k2);
    }
}

}  // namespace kernels
