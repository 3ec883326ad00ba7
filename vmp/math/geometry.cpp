// SPDX-License-Identifier: MIT
#include "vmp/math/geometry.h"

#include <cmath>
#include <glm/gtc/quaternion.hpp>

namespace vmp::geo {

Mat best_rotation(const std::vector<Vec>& a, const std::vector<Vec>& b) {
  double S[3][3] = {};
  for (size_t n = 0; n < a.size() && n < b.size(); ++n)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) S[i][j] += a[n][i] * b[n][j];
  double N[4][4] = {{S[0][0] + S[1][1] + S[2][2], S[1][2] - S[2][1], S[2][0] - S[0][2], S[0][1] - S[1][0]},
                    {S[1][2] - S[2][1], S[0][0] - S[1][1] - S[2][2], S[0][1] + S[1][0], S[2][0] + S[0][2]},
                    {S[2][0] - S[0][2], S[0][1] + S[1][0], -S[0][0] + S[1][1] - S[2][2], S[1][2] + S[2][1]},
                    {S[0][1] - S[1][0], S[2][0] + S[0][2], S[1][2] + S[2][1], -S[0][0] - S[1][1] + S[2][2]}};
  double V[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
  // Cyclic Jacobi: each sweep zeroes every off-diagonal pair once; converges quadratically.
  for (int sweep = 0; sweep < 50; ++sweep) {
    double off = 0;
    for (int p = 0; p < 4; ++p)
      for (int q = p + 1; q < 4; ++q) off += N[p][q] * N[p][q];
    if (off < 1e-30) break;
    for (int p = 0; p < 4; ++p)
      for (int q = p + 1; q < 4; ++q) {
        if (std::fabs(N[p][q]) < 1e-300) continue;
        const double theta = (N[q][q] - N[p][p]) / (2 * N[p][q]);
        const double t = (theta >= 0 ? 1 : -1) / (std::fabs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1 / std::sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < 4; ++k) {  // N <- N J (columns p, q)
          const double kp = N[k][p], kq = N[k][q];
          N[k][p] = c * kp - s * kq, N[k][q] = s * kp + c * kq;
        }
        for (int k = 0; k < 4; ++k) {  // N <- J^T N (rows p, q)
          const double pk = N[p][k], qk = N[q][k];
          N[p][k] = c * pk - s * qk, N[q][k] = s * pk + c * qk;
        }
        for (int k = 0; k < 4; ++k) {
          const double kp = V[k][p], kq = V[k][q];
          V[k][p] = c * kp - s * kq, V[k][q] = s * kp + c * kq;
        }
      }
  }
  int top = 0;
  for (int i = 1; i < 4; ++i)
    if (N[i][i] > N[top][top]) top = i;
  // The eigenvector is the unit quaternion (w, x, y, z) of the rotation.
  const glm::dquat q = glm::normalize(glm::dquat(V[0][top], V[1][top], V[2][top], V[3][top]));
  return glm::mat3_cast(q);
}

}  // namespace vmp::geo
