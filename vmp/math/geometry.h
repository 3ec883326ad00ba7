// SPDX-License-Identifier: MIT
// Host-side 3-D math on GLM, in double: vectors, rotation matrices and the best-fit rotation between
// two point sets. GLM's matrices are column-major (m[column][row]); files, the kernels and the
// body layer hold rotations as row-major float[9], so `from_rows` / `to_rows` convert at that edge.
#pragma once
#include <glm/glm.hpp>
#include <vector>

namespace vmp::geo {

using Vec = glm::dvec3;
using Mat = glm::dmat3;

// The matrix whose rows are r0, r1, r2 (reads as written: rows(...) is R with R[i] its row i).
inline Mat rows(const Vec& r0, const Vec& r1, const Vec& r2) { return glm::transpose(Mat(r0, r1, r2)); }
// A row-major float[9] and back.
inline Mat from_rows(const float* R) {
  return rows({R[0], R[1], R[2]}, {R[3], R[4], R[5]}, {R[6], R[7], R[8]});
}
inline void to_rows(const Mat& m, float* R) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R[3 * i + j] = static_cast<float>(m[j][i]);
}
inline Vec vec3(const float* p) { return {p[0], p[1], p[2]}; }
// The unit vector along a; the zero vector stays zero.
inline Vec unit(const Vec& a) {
  const double n = glm::length(a);
  return n > 1e-12 ? a / n : Vec(0);
}
// The rotation by `radians` about the x, y or z axis ('X' / 'x', ...): BVH channels and ASF dofs.
inline Mat axis_rotation(char axis, double radians) {
  const double c = std::cos(radians), s = std::sin(radians);
  if (axis == 'X' || axis == 'x') return rows({1, 0, 0}, {0, c, -s}, {0, s, c});
  if (axis == 'Y' || axis == 'y') return rows({c, 0, s}, {0, 1, 0}, {-s, 0, c});
  return rows({c, -s, 0}, {s, c, 0}, {0, 0, 1});
}
// The rotation by `radians` about the vertical (+y), the axis the motions' heading turns about.
inline Mat yaw_rotation(double radians) {
  const double c = std::cos(radians), s = std::sin(radians);
  return rows({c, 0, s}, {0, 1, 0}, {-s, 0, c});
}

// From a view frame (x right, y up, looking down -z: the world's and the renderer's convention) to
// the camera frame that capture and its labels use (x right, y down, z forward): a half turn about x.
inline Mat camera_from_view() { return rows({1, 0, 0}, {0, -1, 0}, {0, 0, -1}); }

// The proper rotation R minimising sum |R a_i - b_i|^2 (Horn's quaternion method: the eigenvector of
// the largest eigenvalue of a symmetric 4x4 matrix, found by Jacobi rotations). Never a reflection.
Mat best_rotation(const std::vector<Vec>& a, const std::vector<Vec>& b);

}  // namespace vmp::geo
