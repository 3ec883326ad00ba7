// SPDX-License-Identifier: MIT
// Small 3-D helpers shared by the motion-file code (BVH forward kinematics, retargeting): vectors and
// row-major 3x3 matrices in double.
#pragma once
#include <array>
#include <cmath>
#include <vector>

namespace vmp::geo {

using Vec = std::array<double, 3>;
using Mat = std::array<double, 9>;

inline Vec sub(Vec a, Vec b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline double dot(Vec a, Vec b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec cross(Vec a, Vec b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline Vec unit(Vec a) {  // the zero vector stays zero
  const double n = std::sqrt(dot(a, a));
  return n > 1e-12 ? Vec{a[0] / n, a[1] / n, a[2] / n} : Vec{0, 0, 0};
}
inline Mat mul(const Mat& a, const Mat& b) {
  Mat r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r[3 * i + j] += a[3 * i + k] * b[3 * k + j];
  return r;
}
inline Mat transpose(const Mat& a) { return {a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8]}; }
inline Vec apply(const Mat& m, Vec v) {
  return {m[0] * v[0] + m[1] * v[1] + m[2] * v[2], m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
          m[6] * v[0] + m[7] * v[1] + m[8] * v[2]};
}
inline Mat identity() { return {1, 0, 0, 0, 1, 0, 0, 0, 1}; }

// The proper rotation R minimising sum |R a_i - b_i|^2 (Horn's quaternion method: the eigenvector of
// the largest eigenvalue of a symmetric 4x4 matrix, found by Jacobi rotations). Never a reflection.
Mat best_rotation(const std::vector<Vec>& a, const std::vector<Vec>& b);

}  // namespace vmp::geo
