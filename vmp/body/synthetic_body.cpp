// SPDX-License-Identifier: MIT
#include "vmp/body/synthetic_body.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <glm/glm.hpp>

#include "engine/error.h"
#include "engine/safetensors.h"

namespace vmp {
namespace {

using Vec = glm::dvec3;
Vec unit(Vec a) { return a * (1.0 / std::max(glm::length(a), 1e-12)); }

constexpr int kRings = 287, kSegments = 24;  // 2 + 287 * 24 = 6890 vertices, 2 * 24 * 287 = 13776 faces
constexpr int kParents[24] = {-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21};

// SMPL's rest pose (T-pose), metres, feet on y = 0.
const Vec kJoints[24] = {
    {0, 0.95, 0},          {0.09, 0.88, 0},       {-0.09, 0.88, 0},     {0, 1.05, -0.01},     {0.10, 0.50, 0.01},
    {-0.10, 0.50, 0.01},   {0, 1.18, -0.01},      {0.11, 0.09, -0.02},  {-0.11, 0.09, -0.02}, {0, 1.25, 0},
    {0.12, 0.03, 0.10},    {-0.12, 0.03, 0.10},   {0, 1.46, -0.01},     {0.07, 1.38, -0.01},  {-0.07, 1.38, -0.01},
    {0, 1.56, 0.02},       {0.18, 1.40, -0.02},   {-0.18, 1.40, -0.02}, {0.45, 1.40, -0.03},  {-0.45, 1.40, -0.03},
    {0.70, 1.40, -0.02},   {-0.70, 1.40, -0.02},  {0.79, 1.40, -0.02},  {-0.79, 1.40, -0.02}};
// Where the leaves end: head top, toes, finger tips.
Vec leaf_tip(int j) {
  switch (j) {
    case 15: return {0, 1.72, 0.01};
    case 10: return {0.12, 0.02, 0.17};
    case 11: return {-0.12, 0.02, 0.17};
    case 22: return {0.86, 1.40, -0.02};
    default: return {-0.86, 1.40, -0.02};
  }
}
// Tube radius around the bone that starts at joint j (the part that joint j moves).
double bone_radius(int j) {
  static const double r[24] = {0.12, 0.075, 0.075, 0.13, 0.052, 0.052, 0.14, 0.035, 0.035, 0.12, 0.03, 0.03,
                               0.05, 0.07,  0.07,  0.085, 0.047, 0.047, 0.038, 0.038, 0.028, 0.028, 0.022, 0.022};
  return r[j];
}

struct TourPoint {
  Vec p;
  int bone;    // joint whose transform drives the path leaving this point
  int joint;   // the joint at this point, or -1 for a leaf tip
};

void tour(int j, std::vector<TourPoint>& out, const std::vector<std::vector<int>>& children) {
  out.push_back({kJoints[j], j, j});
  if (children[j].empty()) {
    out.push_back({leaf_tip(j), j, -1});
    out.push_back({kJoints[j], j, j});
    return;
  }
  for (int c : children[j]) {
    tour(c, out, children);
    out.push_back({kJoints[j], j, j});
  }
}

double segment_distance(Vec p, Vec a, Vec b) {
  const Vec ab = b - a;
  const double t = std::clamp(glm::dot(p - a, ab) / std::max(glm::dot(ab, ab), 1e-12), 0.0, 1.0);
  return glm::length(p - (a + ab * t));
}

}  // namespace

SyntheticBody make_synthetic_body() {
  std::vector<std::vector<int>> children(24);
  for (int j = 1; j < 24; ++j) children[kParents[j]].push_back(j);
  std::vector<TourPoint> path;
  tour(0, path, children);
  std::vector<double> arc(path.size(), 0.0);
  for (size_t i = 1; i < path.size(); ++i) arc[i] = arc[i - 1] + glm::length(path[i].p - path[i - 1].p);
  const double L = arc.back();

  // Ring positions along the tour: one exactly at each joint's first visit, the rest evenly spread.
  std::vector<double> ring_s;
  std::vector<int> joint_ring(24, -1);
  std::vector<double> joint_s(24, -1);
  for (size_t i = 0; i < path.size(); ++i)
    if (path[i].joint >= 0 && joint_s[path[i].joint] < 0) joint_s[path[i].joint] = arc[i];
  for (double s : joint_s) ring_s.push_back(s);
  const int free_rings = kRings - 24;
  for (int i = 0; i < free_rings; ++i) ring_s.push_back(L * (i + 0.5) / free_rings);
  std::sort(ring_s.begin(), ring_s.end());
  for (int j = 0; j < 24; ++j)
    joint_ring[j] = int(std::lower_bound(ring_s.begin(), ring_s.end(), joint_s[j] - 1e-12) - ring_s.begin());

  auto locate = [&](double s, Vec& p, Vec& t, int& bone, double& u) {
    size_t i = std::upper_bound(arc.begin(), arc.end(), s) - arc.begin();
    i = std::clamp<size_t>(i, 1, path.size() - 1);
    const double len = std::max(arc[i] - arc[i - 1], 1e-12);
    u = std::clamp((s - arc[i - 1]) / len, 0.0, 1.0);
    p = path[i - 1].p + (path[i].p - path[i - 1].p) * u;
    t = unit(path[i].p - path[i - 1].p);
    // The bone this stretch belongs to: the outward half of an out-and-back leaf walk and every
    // parent -> child stretch are driven by the parent end's joint.
    const int a = path[i - 1].joint, b = path[i].joint;
    bone = a >= 0 && b >= 0 ? (kParents[b] == a ? a : (kParents[a] == b ? b : path[i - 1].bone)) : path[i - 1].bone;
  };

  SyntheticBody out;
  kernels::SmplArrays& A = out.model.arrays;
  const uint32_t V = 2 + kRings * kSegments;
  A.V = V;
  A.S = 10;
  A.v_template.assign(size_t(V) * 3, 0.f);
  std::vector<Vec> center(V), pos(V);
  std::vector<int> vert_bone(V);
  Vec n_prev = {0, 0, 1};
  Vec t_prev = {0, -1, 0};
  for (int r = 0; r < kRings; ++r) {
    Vec c, t;
    int bone;
    double u;
    locate(ring_s[r], c, t, bone, u);
    // A smoothed tangent: the chord over +-2 cm, kept from the last ring where the tour turns back.
    Vec ca, cb, ta, tb;
    int ba, bb;
    double ua, ub;
    locate(std::max(0.0, ring_s[r] - 0.02), ca, ta, ba, ua);
    locate(std::min(L, ring_s[r] + 0.02), cb, tb, bb, ub);
    Vec chord = cb - ca;
    t = glm::length(chord) > 0.01 ? unit(chord) : t_prev;
    // Radius: the bone's (the head widens from the neck), rounded off near leaf tips.
    double radius = bone_radius(bone);
    if (bone == 15) radius = std::min(0.085, 0.05 + 0.035 * std::min(1.0, glm::length(c - kJoints[15]) / 0.04));
    for (int leaf : {10, 11, 15, 22, 23}) {
      const double d = glm::length(c - leaf_tip(leaf));
      const double cap = leaf == 15 ? 0.085 : radius;
      if (d < cap) radius = std::min(radius, std::sqrt(std::max(cap * cap - (cap - d) * (cap - d), 1e-6)));
    }
    // Parallel transport of the cross-section frame.
    Vec n = n_prev - t * glm::dot(n_prev, t);
    if (glm::length(n) < 1e-6) n = glm::cross(t, Vec(1, 0, 0));
    n = unit(n);
    const Vec b = glm::cross(t, n);
    for (int k = 0; k < kSegments; ++k) {
      const double th = 2 * M_PI * k / kSegments;
      const int v = 1 + r * kSegments + k;
      pos[v] = c + (n * std::cos(th) + b * std::sin(th)) * radius;
      center[v] = c;
      vert_bone[v] = bone;
    }
    n_prev = n;
    t_prev = t;
  }
  // Poles just past both ends of the tour (it starts and ends at the pelvis).
  pos[0] = kJoints[0] + Vec{0, 0.02, 0};
  pos[V - 1] = kJoints[0] - Vec{0, 0.02, 0};
  center[0] = center[V - 1] = kJoints[0];
  vert_bone[0] = vert_bone[V - 1] = 0;
  for (uint32_t v = 0; v < V; ++v)
    for (int k = 0; k < 3; ++k) A.v_template[3 * v + k] = static_cast<float>(pos[v][k]);

  // Faces: the caps, then two triangles per quad between neighbouring rings.
  auto ring_v = [](int r, int k) { return uint32_t(1 + r * kSegments + (k % kSegments)); };
  std::vector<uint32_t>& F = out.model.faces;
  for (int k = 0; k < kSegments; ++k) F.insert(F.end(), {0u, ring_v(0, k + 1), ring_v(0, k)});
  for (int r = 0; r + 1 < kRings; ++r)
    for (int k = 0; k < kSegments; ++k) {
      F.insert(F.end(), {ring_v(r, k), ring_v(r, k + 1), ring_v(r + 1, k)});
      F.insert(F.end(), {ring_v(r + 1, k), ring_v(r, k + 1), ring_v(r + 1, k + 1)});
    }
  for (int k = 0; k < kSegments; ++k) F.insert(F.end(), {V - 1, ring_v(kRings - 1, k), ring_v(kRings - 1, k + 1)});

  // Skinning weights: a Gaussian of the distance to each joint's bones, normalised.
  std::vector<std::vector<std::pair<Vec, Vec>>> bones(24);
  for (int j = 0; j < 24; ++j) {
    for (int c : children[j]) bones[j].push_back({kJoints[j], kJoints[c]});
    if (children[j].empty()) bones[j].push_back({kJoints[j], leaf_tip(j)});
  }
  A.weights.assign(size_t(V) * 24, 0.f);
  for (uint32_t v = 0; v < V; ++v) {
    double w[24], sum = 0;
    for (int j = 0; j < 24; ++j) {
      double d = 1e9;
      for (auto& bn : bones[j]) d = std::min(d, segment_distance(center[v], bn.first, bn.second));
      const double sigma = 0.045;
      w[j] = std::exp(-(d * d) / (2 * sigma * sigma)) + (j == vert_bone[v] ? 1e-3 : 0.0);
      sum += w[j];
    }
    for (int j = 0; j < 24; ++j) A.weights[size_t(v) * 24 + j] = static_cast<float>(w[j] / sum);
  }

  // Shape directions [V, 3, 10].
  A.shapedirs.assign(size_t(V) * 30, 0.f);
  auto sd = [&](uint32_t v, int k, int l) -> float& { return A.shapedirs[(size_t(v) * 3 + k) * 10 + l]; };
  for (uint32_t v = 0; v < V; ++v) {
    const Vec p = pos[v], radial = p - center[v];
    sd(v, 1, 0) = static_cast<float>(0.06 * p[1]);                                   // height
    for (int k = 0; k < 3; ++k) sd(v, k, 1) = static_cast<float>(0.15 * radial[k]);  // girth
    if (std::fabs(center[v][0]) > 0.18 && center[v][1] > 1.2)                        // arm length
      sd(v, 0, 2) = static_cast<float>(0.08 * (center[v][0] - std::copysign(0.18, center[v][0])));
    if (center[v][1] < 0.88) sd(v, 1, 3) = static_cast<float>(-0.1 * (0.88 - center[v][1]));  // leg length
    if (center[v][1] > 1.3 && std::fabs(center[v][0]) > 0.05)                                 // shoulders
      sd(v, 0, 4) = static_cast<float>(std::copysign(0.02, center[v][0]));
    const double belly = std::exp(-std::pow((center[v][1] - 1.1) / 0.1, 2)) * std::max(0.0, radial[2]);
    sd(v, 2, 5) = static_cast<float>(0.3 * belly);
    for (int l = 6; l < 10; ++l)
      for (int k = 0; k < 3; ++k) sd(v, k, l) = static_cast<float>(0.004 * std::sin(3.0 * l * p[1] + 2.0 * k + p[0] * l));
  }
  // Pose correctives [V, 3, 207]: small, smooth, only where the feature's joint has influence.
  A.posedirs.assign(size_t(V) * 3 * 207, 0.f);
  for (uint32_t v = 0; v < V; ++v)
    for (int e = 0; e < 207; ++e) {
      const int j = e / 9 + 1;
      const double w = A.weights[size_t(v) * 24 + j];
      if (w < 1e-3) continue;
      const Vec radial = pos[v] - center[v];
      for (int k = 0; k < 3; ++k)
        A.posedirs[(size_t(v) * 3 + k) * 207 + e] = static_cast<float>(0.01 * w * radial[k] * std::sin(e * 0.7 + k));
    }
  // Regressors: the mean of the ring on each joint (exactly the joint), and LSP's 14 joints.
  A.J_regressor.assign(size_t(24) * V, 0.f);
  auto ring_row = [&](std::vector<float>& M, int row, int ring) {
    for (int k = 0; k < kSegments; ++k) M[size_t(row) * V + ring_v(ring, k)] = 1.f / kSegments;
  };
  for (int j = 0; j < 24; ++j) ring_row(A.J_regressor, j, joint_ring[j]);
  out.J_regressor_lsp14.assign(size_t(14) * V, 0.f);
  const int lsp[13] = {8, 5, 2, 1, 4, 7, 21, 19, 17, 16, 18, 20, 12};
  for (int i = 0; i < 13; ++i) ring_row(out.J_regressor_lsp14, i, joint_ring[lsp[i]]);
  int top = 0;
  for (int r = 0; r < kRings; ++r) {
    Vec c, t;
    int bone;
    double u;
    locate(ring_s[r], c, t, bone, u);
    if (glm::length(c - leaf_tip(15)) < glm::length(pos[ring_v(top, 0)] - leaf_tip(15))) top = r;
  }
  ring_row(out.J_regressor_lsp14, 13, top);
  A.parents.assign(kParents, kParents + 24);
  out.rest_joints.resize(72);
  for (int j = 0; j < 24; ++j)
    for (int k = 0; k < 3; ++k) out.rest_joints[3 * j + k] = static_cast<float>(kJoints[j][k]);
  out.model.source = "synthetic body";
  validate(out.model);
  return out;
}

void write_body_model(const std::string& path, const SyntheticBody& b) {
  const kernels::SmplArrays& a = b.model.arrays;
  std::vector<int64_t> kt(48);
  for (int j = 0; j < 24; ++j) {
    kt[j] = a.parents[j] < 0 ? 4294967295LL : a.parents[j];
    kt[24 + j] = j;
  }
  std::vector<int64_t> faces(b.model.faces.begin(), b.model.faces.end());
  engine::write_safetensors(
      path,
      {{"v_template", {a.V, 3}, a.v_template, {}},
       {"shapedirs", {a.V, 3, a.S}, a.shapedirs, {}},
       {"posedirs", {a.V, 3, 207}, a.posedirs, {}},
       {"J_regressor", {24, a.V}, a.J_regressor, {}},
       {"weights", {a.V, 24}, a.weights, {}},
       {"kintree_table", {2, 24}, {}, kt},
       {"f", {faces.size() / 3, 3}, {}, faces},
       {"J_regressor_lsp14", {14, a.V}, b.J_regressor_lsp14, {}}},
      {{"source", "vmp synthetic body (SMPL-format stand-in, not SMPL)"}});
}

}  // namespace vmp
