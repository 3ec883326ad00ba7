// SPDX-License-Identifier: MIT
#include "vmp/motion/skinned_motion.h"

#include <algorithm>
#include <glm/gtc/quaternion.hpp>
#include <numeric>

#include "vmp/math/geometry.h"
#include "vmp/math/rotations.h"
#include "vmp/motion/clips.h"

namespace vmp {

SkinnedMesh skinned_mesh(const BodyModel& body, const std::vector<float>& betas) {
  const auto& a = body.arrays;
  SkinnedMesh s;
  const std::vector<double> shaped = shaped_vertices(body, betas);
  s.positions.assign(shaped.begin(), shaped.end());
  s.joints.assign(size_t(a.V) * 4, 0);
  s.weights.assign(size_t(a.V) * 4, 0.f);
  for (uint32_t v = 0; v < a.V; ++v) {
    const float* w = &a.weights[size_t(v) * 24];
    int order[24];
    std::iota(order, order + 24, 0);
    std::partial_sort(order, order + 4, order + 24, [&](int x, int y) { return w[x] > w[y]; });
    float sum = 0;
    for (int k = 0; k < 4; ++k) sum += w[order[k]];
    for (int k = 0; k < 4; ++k) {
      s.joints[4 * v + k] = uint8_t(order[k]);
      s.weights[4 * v + k] = sum > 0 ? w[order[k]] / sum : (k == 0 ? 1.f : 0.f);
    }
  }
  s.rest_joints = rest_joints_of(body, betas);
  return s;
}

std::vector<float> joint_quaternions(const MotionClip& m) {
  std::vector<float> q(size_t(m.frames) * 24 * 4);
  for (int j = 0; j < 24; ++j) {
    glm::dquat previous(1, 0, 0, 0);
    for (uint32_t t = 0; t < m.frames; ++t) {
      float R[9];
      rot::axis_angle_to_matrix(&m.poses[size_t(t) * 72 + 3 * j], R);
      glm::dquat r = glm::normalize(glm::quat_cast(geo::from_rows(R)));
      if (glm::dot(r, previous) < 0) r = -r;
      previous = r;
      float* out = &q[(size_t(t) * 24 + j) * 4];
      out[0] = float(r.x), out[1] = float(r.y), out[2] = float(r.z), out[3] = float(r.w);
    }
  }
  return q;
}

std::vector<float> root_path(const MotionClip& m, const std::vector<float>& rest_joints) {
  std::vector<float> root(size_t(m.frames) * 3);
  for (uint32_t t = 0; t < m.frames; ++t)
    for (int k = 0; k < 3; ++k) root[size_t(t) * 3 + k] = rest_joints[k] + m.trans[size_t(t) * 3 + k];
  return root;
}

std::vector<float> posed_joints(const MotionClip& m, const std::vector<float>& J, const int32_t* parents) {
  std::vector<float> out(size_t(m.frames) * 24 * 3);
  for (uint32_t t = 0; t < m.frames; ++t) {
    geo::Mat global[24];
    geo::Vec position[24];
    for (int j = 0; j < 24; ++j) {
      float R[9];
      rot::axis_angle_to_matrix(&m.poses[size_t(t) * 72 + 3 * j], R);
      const geo::Mat local = geo::from_rows(R);
      const int p = parents[j];
      if (p < 0) {
        global[j] = local;
        position[j] = geo::vec3(&J[0]) + geo::vec3(&m.trans[size_t(t) * 3]);
      } else {
        global[j] = global[p] * local;
        position[j] = position[p] + global[p] * (geo::vec3(&J[3 * j]) - geo::vec3(&J[3 * p]));
      }
      for (int k = 0; k < 3; ++k) out[(size_t(t) * 24 + j) * 3 + k] = float(position[j][k]);
    }
  }
  return out;
}

}  // namespace vmp
