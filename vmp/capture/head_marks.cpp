// SPDX-License-Identifier: MIT
#include "vmp/capture/head_marks.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "engine/error.h"
#include "vmp/capture/scene_random.h"
#include "vmp/math/geometry.h"
#include "vmp/motion/clips.h"

namespace vmp {

namespace {

constexpr int kHeadJoint = 15;

int strongest_joint(const kernels::SmplArrays& a, uint32_t v) {
  const float* w = &a.weights[size_t(v) * 24];
  return int(std::max_element(w, w + 24) - w);
}

// Where a ray from far in front (+z) at (x, y) first meets the head, as an anchor.
std::optional<MarkAnchor> front_of_head(const BodyModel& body, const std::vector<uint8_t>& head, double x, double y) {
  const float* p = body.arrays.v_template.data();
  std::optional<MarkAnchor> best;
  double best_z = -1e9;
  for (size_t f = 0; f < head.size(); ++f) {
    if (!head[f]) continue;
    const uint32_t* c = &body.faces[3 * f];
    const double ax = p[3 * c[0]], ay = p[3 * c[0] + 1], bx = p[3 * c[1]], by = p[3 * c[1] + 1];
    const double cx = p[3 * c[2]], cy = p[3 * c[2] + 1];
    // Barycentric coordinates of (x, y) in the face's projection on the xy plane.
    const double det = (bx - ax) * (cy - ay) - (cx - ax) * (by - ay);
    if (std::fabs(det) < 1e-14) continue;
    const double u = ((x - ax) * (cy - ay) - (cx - ax) * (y - ay)) / det;
    const double v = ((bx - ax) * (y - ay) - (x - ax) * (by - ay)) / det;
    if (u < 0 || v < 0 || u + v > 1) continue;
    const double z = (1 - u - v) * p[3 * c[0] + 2] + u * p[3 * c[1] + 2] + v * p[3 * c[2] + 2];
    if (z > best_z) best_z = z, best = MarkAnchor{uint32_t(f), float(u), float(v)};
  }
  return best;
}

}  // namespace

HeadMarks head_marks(const BodyModel& body) {
  const kernels::SmplArrays& a = body.arrays;
  if (body.faces.empty()) VMP_FAIL("head_marks: the body has no faces");
  if (a.weights.size() != size_t(a.V) * 24 || a.J_regressor.size() != size_t(24) * a.V)
    VMP_FAIL("head_marks: the body's skinning weights or joint regressor are not [V, 24] / [24, V]");
  HeadMarks out;
  const size_t F = body.faces.size() / 3;
  out.head_faces.assign(F, 0);
  std::vector<uint8_t> corner(a.V, 0);
  for (size_t f = 0; f < F; ++f) {
    for (int k = 0; k < 3; ++k)
      if (body.faces[3 * f + k] >= a.V) VMP_FAIL("head_marks: a face names a vertex the body does not have");
    if (strongest_joint(a, body.faces[3 * f]) != kHeadJoint) continue;
    out.head_faces[f] = 1;
    for (int k = 0; k < 3; ++k) corner[body.faces[3 * f + k]] = 1;
  }
  for (uint32_t v = 0; v < a.V; ++v)
    if (corner[v]) out.head_vertices.push_back(v);
  if (out.head_vertices.empty()) VMP_FAIL("head_marks: no face of the body is on its head (joint 15)");
  const std::vector<float> rest = rest_joints_of(body);
  const double jx = rest[3 * kHeadJoint], jy = rest[3 * kHeadJoint + 1];  // the head joint at rest
  // Ellipses about the head joint (metres; x the body's left): eyes, brows, mouth.
  struct Shape {
    double x, y, half_w, half_h;
    uint8_t part;
  };
  const Shape shapes[] = {{0.033, 0.100, 0.014, 0.0065, kEyesPart}, {-0.033, 0.100, 0.014, 0.0065, kEyesPart},
                          {0.035, 0.121, 0.017, 0.0035, kEyesPart}, {-0.035, 0.121, 0.017, 0.0035, kEyesPart},
                          {0.0, 0.030, 0.024, 0.0060, kLipsPart}};
  constexpr int kOutline = 12;
  for (const Shape& s : shapes) {
    HeadMarks::Mark m;
    m.part = s.part;
    for (int i = 0; i < kOutline; ++i) {
      const double th = 2 * M_PI * i / kOutline;
      const auto hit = front_of_head(body, out.head_faces, jx + s.x + s.half_w * std::cos(th), jy + s.y + s.half_h * std::sin(th));
      if (hit) m.outline.push_back(*hit);
    }
    if (m.outline.size() == kOutline) out.marks.push_back(std::move(m));  // a mark off the head's edge is left out
  }
  return out;
}

std::vector<RenderMark> place_head_marks(const HeadMarks& h, const float* verts, const std::vector<uint32_t>& faces) {
  geo::Vec centre(0, 0, 0);
  for (uint32_t v : h.head_vertices) centre += geo::vec3(verts + 3 * size_t(v));
  centre /= double(std::max<size_t>(1, h.head_vertices.size()));
  std::vector<RenderMark> out;
  for (const HeadMarks::Mark& m : h.marks) {
    RenderMark r;
    r.part = m.part;
    geo::Vec middle(0, 0, 0);
    for (const MarkAnchor& an : m.outline) {
      if (3 * size_t(an.face) + 2 >= faces.size()) VMP_FAIL("place_head_marks: the marks are for another mesh");
      const uint32_t* c = &faces[3 * size_t(an.face)];
      const geo::Vec p = geo::vec3(verts + 3 * size_t(c[0])) * double(1 - an.u - an.v) +
                         geo::vec3(verts + 3 * size_t(c[1])) * double(an.u) + geo::vec3(verts + 3 * size_t(c[2])) * double(an.v);
      r.outline.push_back({float(p.x), float(p.y), float(p.z)});
      middle += p / double(m.outline.size());
    }
    const geo::Vec outward = geo::unit(middle - centre);
    r.outward = {float(outward.x), float(outward.y), float(outward.z)};
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace vmp
