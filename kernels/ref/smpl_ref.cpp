// SPDX-License-Identifier: MIT
#include <array>

#include "kernels/smpl.h"

namespace kernels {

void smpl_ref(const SmplArrays& b, uint32_t frames, const float* rotmats, const float* betas, const float* trans,
              float* verts, float* joints) {
  const uint32_t V = b.V, S = b.S, J = kSmplJoints;
  std::vector<double> vs(3 * size_t(V)), vp(3 * size_t(V));
  for (uint32_t f = 0; f < frames; ++f) {
    const float* R = rotmats + size_t(f) * J * 9;
    const float* beta = betas + size_t(f) * round_up4(S);
    for (size_t i = 0; i < 3 * size_t(V); ++i) {  // 1. shape blend
      double x = b.v_template[i];
      for (uint32_t l = 0; l < S; ++l) x += double(beta[l]) * b.shapedirs[i * S + l];
      vs[i] = x;
    }
    std::vector<std::array<double, 3>> Jr(J, {0, 0, 0});  // 2. rest joints from the shaped mesh
    for (uint32_t j = 0; j < J; ++j)
      for (uint32_t v = 0; v < V; ++v)
        for (int k = 0; k < 3; ++k) Jr[j][k] += double(b.J_regressor[size_t(j) * V + v]) * vs[3 * size_t(v) + k];
    double feat[207];  // 4. pose blend
    for (uint32_t j = 1; j < J; ++j)
      for (int e = 0; e < 9; ++e) feat[9 * (j - 1) + e] = double(R[9 * j + e]) - (e % 4 == 0 ? 1.0 : 0.0);
    for (size_t i = 0; i < 3 * size_t(V); ++i) {
      double x = vs[i];
      for (int e = 0; e < 207; ++e) x += feat[e] * b.posedirs[i * 207 + e];
      vp[i] = x;
    }
    // 5. chain
    std::vector<std::array<double, 9>> GR(J);
    std::vector<std::array<double, 3>> Gt(J);
    std::vector<std::array<double, 12>> A(J);
    for (uint32_t i = 0; i < J; ++i) {
      const int p = b.parents[i];
      std::array<double, 9> Ri;
      for (int e = 0; e < 9; ++e) Ri[e] = R[9 * i + e];
      if (p < 0) {
        GR[i] = Ri;
        Gt[i] = Jr[i];
      } else {
        const double rel[3] = {Jr[i][0] - Jr[p][0], Jr[i][1] - Jr[p][1], Jr[i][2] - Jr[p][2]};
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) {
            double x = 0;
            for (int k = 0; k < 3; ++k) x += GR[p][3 * r + k] * Ri[3 * k + c];
            GR[i][3 * r + c] = x;
          }
          Gt[i][r] = GR[p][3 * r] * rel[0] + GR[p][3 * r + 1] * rel[1] + GR[p][3 * r + 2] * rel[2] + Gt[p][r];
        }
      }
      for (int r = 0; r < 3; ++r) {
        joints[(size_t(f) * J + i) * 3 + r] = static_cast<float>(Gt[i][r] + trans[3 * f + r]);
        double rj = 0;
        for (int c = 0; c < 3; ++c) {
          A[i][4 * r + c] = GR[i][3 * r + c];
          rj += GR[i][3 * r + c] * Jr[i][c];
        }
        A[i][4 * r + 3] = Gt[i][r] - rj;
      }
    }
    for (uint32_t v = 0; v < V; ++v) {  // 6. skinning
      double T[12] = {0};
      for (uint32_t j = 0; j < J; ++j)
        for (int e = 0; e < 12; ++e) T[e] += double(b.weights[size_t(v) * J + j]) * A[j][e];
      for (int r = 0; r < 3; ++r)
        verts[(size_t(f) * V + v) * 3 + r] = static_cast<float>(
            T[4 * r] * vp[3 * v] + T[4 * r + 1] * vp[3 * v + 1] + T[4 * r + 2] * vp[3 * v + 2] + T[4 * r + 3] + trans[3 * f + r]);
    }
  }
}

}  // namespace kernels
