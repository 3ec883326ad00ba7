// SPDX-License-Identifier: MIT
#include "vmp/motion/posed_joints.h"

#include "vmp/math/rotations.h"
#include "vmp/motion/clips.h"

namespace vmp {

RestJoints rest_joints_linear(const BodyModel& body, uint32_t betas) {
  RestJoints r;
  r.base = rest_joints_of(body);
  r.parents = body.arrays.parents;
  for (uint32_t k = 0; k < betas; ++k) {
    std::vector<float> e(betas, 0.f);
    e[k] = 1.f;
    std::vector<float> d = rest_joints_of(body, e);
    for (size_t i = 0; i < d.size(); ++i) d[i] -= r.base[i];
    r.dirs.push_back(std::move(d));
  }
  return r;
}

void pose_bones(const RestJoints& rest, const float* motion, double J[72], geo::Mat G[24], geo::Vec X[24]) {
  for (int i = 0; i < 72; ++i) J[i] = rest.base[i];
  for (size_t k = 0; k < rest.dirs.size(); ++k)
    for (int i = 0; i < 72; ++i) J[i] += double(motion[147 + k]) * rest.dirs[k][i];
  for (int j = 0; j < 24; ++j) {
    float r[9];
    rot::rot6d_to_matrix(&motion[3 + 6 * j], r);
    const geo::Mat R = geo::from_rows(r);
    const geo::Vec Jj(J[3 * j], J[3 * j + 1], J[3 * j + 2]);
    const int p = rest.parents[j];
    if (p < 0) {
      G[j] = R, X[j] = Jj;
    } else {
      G[j] = G[p] * R;
      X[j] = X[p] + G[p] * (Jj - geo::Vec(J[3 * p], J[3 * p + 1], J[3 * p + 2]));
    }
  }
}

}  // namespace vmp
