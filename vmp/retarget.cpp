// SPDX-License-Identifier: MIT
#include "vmp/retarget.h"

#include <cmath>

#include "engine/error.h"
#include "vmp/geometry.h"

namespace vmp {
namespace {

using namespace geo;

// The smallest rotation taking unit vector a onto unit vector b.
Mat min_rotation(Vec a, Vec b) {
  const Vec v = cross(a, b);
  const double c = dot(a, b), s = std::sqrt(dot(v, v));
  if (s < 1e-9) {
    if (c > 0) return identity();
    // Opposite: half a turn about any axis perpendicular to a.
    Vec axis = unit(cross(a, std::fabs(a[0]) < 0.9 ? Vec{1, 0, 0} : Vec{0, 1, 0}));
    return {2 * axis[0] * axis[0] - 1, 2 * axis[0] * axis[1], 2 * axis[0] * axis[2], 2 * axis[1] * axis[0],
            2 * axis[1] * axis[1] - 1, 2 * axis[1] * axis[2], 2 * axis[2] * axis[0], 2 * axis[2] * axis[1],
            2 * axis[2] * axis[2] - 1};
  }
  const Vec k = {v[0] / s, v[1] / s, v[2] / s};
  const Mat K = {0, -k[2], k[1], k[2], 0, -k[0], -k[1], k[0], 0};
  const Mat K2 = mul(K, K);
  Mat R = identity();
  for (int i = 0; i < 9; ++i) R[i] += s * K[i] + (1 - c) * K2[i];
  return R;
}

}  // namespace

const std::array<const char*, 24>& cmu_to_smpl_joint_names() {
  static const std::array<const char*, 24> names = {
      "Hips",      "LeftHip",    "RightHip",     "lowerback",     "LeftKnee",  "RightKnee",
      "Chest",     "LeftAnkle",  "RightAnkle",   "Chest2",        "LeftToe",   "RightToe",
      "Neck",      "LeftCollar", "RightCollar",  "Head",          "LeftShoulder", "RightShoulder",
      "LeftElbow", "RightElbow", "LeftWrist",    "RightWrist",    "lhand",     "rhand"};
  return names;
}

std::vector<std::array<double, 3>> cmu_positions_as_smpl(const BvhMotion& m, size_t frame) {
  const auto world = m.world_positions(frame);
  std::vector<std::array<double, 3>> out;
  for (const char* name : cmu_to_smpl_joint_names()) {
    const int j = m.find(name);
    if (j < 0) VMP_FAIL(std::string("BVH has no joint ") + name + " (CMU's 31-joint skeleton expected)");
    out.push_back(world[j]);
  }
  return out;
}

SmplPose retarget_to_smpl(const std::vector<std::array<double, 3>>& P, const std::vector<float>& rest,
                          const std::vector<int32_t>& parents) {
  if (P.size() != 24 || rest.size() != 72 || parents.size() != 24) VMP_FAIL("retarget: 24 SMPL joints expected");
  auto J = [&](int j) { return Vec{rest[3 * j], rest[3 * j + 1], rest[3 * j + 2]}; };
  std::vector<std::vector<int>> children(24);
  for (int j = 1; j < 24; ++j) children[parents[j]].push_back(j);
  std::vector<Mat> G(24);
  for (int j = 0; j < 24; ++j) {
    const Mat parent = j == 0 ? identity() : G[parents[j]];
    if (children[j].empty()) {
      G[j] = parent;
    } else if (children[j].size() == 1) {
      const int c = children[j][0];
      const Vec rest_dir = apply(parent, unit(sub(J(c), J(j)))), posed_dir = unit(sub(P[c], P[j]));
      // A bone the other skeleton does not have (CMU's wrist and hand share a point): no direction
      // to follow, so the joint keeps its parent's orientation.
      G[j] = dot(posed_dir, posed_dir) > 0.5 ? mul(min_rotation(rest_dir, posed_dir), parent) : parent;
    } else {
      std::vector<Vec> a, b;
      for (int c : children[j]) {
        // A bone the other skeleton lacks (CMU's collars start where its chest ends) gives no
        // direction: aim at the next joint down that is apart from this one instead.
        int t = c;
        while (dot(sub(P[t], P[j]), sub(P[t], P[j])) < 1e-4 && children[t].size() == 1) t = children[t][0];
        const Vec posed = sub(P[t], P[j]);
        if (dot(posed, posed) < 1e-12) continue;
        a.push_back(unit(sub(J(t), J(j))));
        b.push_back(unit(posed));
      }
      if (a.empty()) {
        G[j] = parent;
      } else if (a.size() == 1) {  // one direction fixes no turn about itself: the smallest turn, as above
        G[j] = mul(min_rotation(apply(parent, a[0]), b[0]), parent);
      } else {
        G[j] = best_rotation(a, b);
      }
    }
  }
  SmplPose pose;
  pose.rotmats.resize(24 * 9);
  for (int j = 0; j < 24; ++j) {
    const Mat local = j == 0 ? G[0] : mul(transpose(G[parents[j]]), G[j]);
    for (int e = 0; e < 9; ++e) pose.rotmats[9 * j + e] = static_cast<float>(local[e]);
  }
  for (int k = 0; k < 3; ++k) pose.trans[k] = static_cast<float>(P[0][k] - J(0)[k]);
  return pose;
}

}  // namespace vmp
