// SPDX-License-Identifier: MIT
#include "vmp/motion/retarget.h"

#include <cmath>

#include "engine/error.h"
#include "vmp/math/geometry.h"

namespace vmp {
namespace {

using namespace geo;

// The smallest rotation taking unit vector a onto unit vector b (Rodrigues about a x b).
Mat min_rotation(const Vec& a, const Vec& b) {
  const Vec v = glm::cross(a, b);
  const double c = glm::dot(a, b), s = glm::length(v);
  if (s < 1e-9) {
    if (c > 0) return Mat(1.0);
    // Opposite: half a turn about any axis perpendicular to a, 2 u u^T - I.
    const Vec axis = unit(glm::cross(a, std::fabs(a.x) < 0.9 ? Vec(1, 0, 0) : Vec(0, 1, 0)));
    return 2.0 * glm::outerProduct(axis, axis) - Mat(1.0);
  }
  const Vec k = v / s;
  const Mat K = rows({0, -k.z, k.y}, {k.z, 0, -k.x}, {-k.y, k.x, 0});  // K x = k cross x
  return Mat(1.0) + s * K + (1 - c) * (K * K);
}

// SMPL's collars (13, 14): the joints a parent with several children aims past (see below).
bool aims_past(int joint) { return joint == 13 || joint == 14; }

}  // namespace

SmplPose retarget_to_smpl(const std::vector<geo::Vec>& P, const std::vector<float>& rest,
                          const std::vector<int32_t>& parents) {
  if (P.size() != 24 || rest.size() != 72 || parents.size() != 24) VMP_FAIL("retarget: 24 SMPL joints expected");
  auto J = [&](int j) { return vec3(&rest[3 * j]); };
  std::vector<std::vector<int>> children(24);
  for (int j = 1; j < 24; ++j) children[parents[j]].push_back(j);
  std::vector<Mat> G(24);
  for (int j = 0; j < 24; ++j) {
    const Mat parent = j == 0 ? Mat(1.0) : G[parents[j]];
    if (children[j].empty()) {
      G[j] = parent;
    } else if (children[j].size() == 1) {
      const int c = children[j][0];
      const Vec rest_dir = parent * unit(J(c) - J(j)), posed_dir = unit(P[c] - P[j]);
      // A bone the other skeleton does not have (CMU's wrist and hand share a point): no direction
      // to follow, so the joint keeps its parent's orientation.
      G[j] = glm::dot(posed_dir, posed_dir) > 0.5 ? min_rotation(rest_dir, posed_dir) * parent : parent;
    } else {
      std::vector<Vec> a, b;
      for (int c : children[j]) {
        // The chest aims at the shoulders, past the collars: rigs put the collars' inner ends in
        // different places (SMPL beside the sternum, CMU's ASF both at the top of the thorax, on the
        // midline, where they fix no turn about the spine and the chest spins), but every rig puts
        // the shoulders at the tops of the arms.
        int t = aims_past(c) && children[c].size() == 1 ? children[c][0] : c;
        // A bone the other skeleton lacks (CMU's collars start where its chest ends) gives no
        // direction: aim at the next joint down that is apart from this one instead.
        while (glm::distance(P[t], P[j]) < 1e-2 && children[t].size() == 1) t = children[t][0];
        const Vec posed = P[t] - P[j];
        if (glm::length(posed) < 1e-6) continue;
        a.push_back(unit(J(t) - J(j)));
        b.push_back(unit(posed));
      }
      if (a.empty()) {
        G[j] = parent;
      } else if (a.size() == 1) {  // one direction fixes no turn about itself: the smallest turn, as above
        G[j] = min_rotation(parent * a[0], b[0]) * parent;
      } else {
        G[j] = best_rotation(a, b);
      }
    }
  }
  SmplPose pose;
  pose.rotmats.resize(24 * 9);
  for (int j = 0; j < 24; ++j) {
    const Mat local = j == 0 ? G[0] : glm::transpose(G[parents[j]]) * G[j];
    to_rows(local, &pose.rotmats[9 * j]);
  }
  for (int k = 0; k < 3; ++k) pose.trans[k] = static_cast<float>(P[0][k] - J(0)[k]);
  return pose;
}

}  // namespace vmp
