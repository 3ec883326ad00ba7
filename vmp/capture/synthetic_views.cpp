// SPDX-License-Identifier: MIT
#include "vmp/capture/synthetic_views.h"

#include <cmath>
#include <optional>

#include "engine/error.h"
#include "vmp/capture/render.h"
#include "vmp/math/geometry.h"
#include "vmp/math/rotations.h"
#include "vmp/motion/clips.h"

namespace vmp {

BodyDressing dress_body(const BodyModel& body) { return {clothing_parts(body), head_marks(body)}; }

SyntheticView render_view(Model& model, const MotionClip& m, const SyntheticViewOptions& o) {
  if (!model.body() || model.body()->faces.empty()) VMP_FAIL("render_view: the body model has no faces to draw");
  if (m.frames == 0) VMP_FAIL("render_view: the motion has no frames");
  if (o.look && o.look->size != int(o.size)) VMP_FAIL("render_view: the look was made for another crop size");
  const uint32_t T = m.frames, V = model.body()->arrays.V, S = o.size;
  const SceneCamera& cam = o.camera;
  // Posed without translation: the crop follows the pelvis, so the translation only matters as a label
  // (and for how the background slides behind the person).
  std::vector<float> joints, verts;
  model.pose(posing_features(m, 0, T, false), T, joints, verts);

  const geo::Mat view = geo::axis_rotation('z', glm::radians(double(cam.roll_deg))) *
                        geo::axis_rotation('x', glm::radians(double(cam.pitch_deg))) *
                        geo::yaw_rotation(glm::radians(double(cam.yaw_deg)));
  const geo::Mat C = geo::camera_from_view() * view;  // world (y up) -> camera (y down)
  SyntheticView out;
  out.frames = T, out.size = S;
  out.images.resize(size_t(T) * S * S * 3);
  out.joints_2d.resize(size_t(T) * 48);
  out.cam.resize(size_t(T) * 3);
  out.motion = m;
  const float scale = 2.f / cam.view_height_m;
  const std::vector<float> J0 = rest_joints_of(*model.body(), m.betas);
  RenderOptions r;
  r.width = r.height = int(S);
  r.view_height_m = cam.view_height_m;
  r.camera_distance_m = cam.camera_distance_m;
  r.yaw_deg = 0;
  std::optional<BodyDressing> own_dressing;
  if (o.look && !o.dressing) own_dressing = dress_body(*model.body());
  const BodyDressing* dressing = o.dressing ? o.dressing : own_dressing ? &*own_dressing : nullptr;
  if (o.look) {
    r.face_parts = dressing->face_parts;
    r.mark_surface = dressing->head.head_faces;
    r.part_colours.assign(o.look->colours.begin(), o.look->colours.end());
    r.colour_floor = o.look->colour_floor;
    r.light = o.look->light;
    r.ambient = o.look->ambient;
  }
  const double pixels_per_m = S / double(cam.view_height_m);
  const geo::Vec start = view * geo::vec3(&m.trans[0]);
  std::vector<float> turned(size_t(V) * 3);
  for (uint32_t t = 0; t < T; ++t) {
    // The image: the mesh turned into the view, drawn y-up (the renderer flips y), centred on the
    // pelvis plus the box jitter.
    const float* p = &verts[size_t(t) * V * 3];
    for (uint32_t v = 0; v < V; ++v) {
      const geo::Vec w = view * geo::vec3(p + 3 * v);
      for (int k = 0; k < 3; ++k) turned[3 * v + k] = float(w[k]);
    }
    const float* posed = &joints[size_t(t) * 72];
    const geo::Vec centre = view * geo::vec3(posed) + geo::Vec(cam.offset_x_m, cam.offset_y_m, 0);
    r.center_x = float(centre[0]), r.center_y = float(centre[1]), r.center_z = float(centre[2]);
    if (o.look) {
      // The crop follows the person across a still scene: the background slides the other way.
      const geo::Vec moved = view * geo::vec3(&m.trans[3 * t]) - start;
      r.background = background_window(*o.look, int(std::lround(S / 2.0 + moved.x * pixels_per_m)),
                                       int(std::lround(S / 2.0 - moved.y * pixels_per_m)));
    }
    if (o.look) r.marks = place_head_marks(dressing->head, turned.data(), model.body()->faces);
    std::vector<uint8_t> img = render_mesh(turned.data(), V, model.body()->faces, r);
    if (o.look) finish_picture(img, *o.look, uint64_t(t) * 2654435761u + S);
    std::copy(img.begin(), img.end(), out.images.begin() + size_t(t) * S * S * 3);
    // The labels, in the camera frame. Posed from the camera-frame label without translation the
    // pelvis sits at the rest pelvis J0 (the root turns about it), so the camera that centres it is
    // [s, -J0x - ox, -J0y + oy] (the camera's y points down).
    out.cam[3 * t] = scale;
    out.cam[3 * t + 1] = -J0[0] - cam.offset_x_m;
    out.cam[3 * t + 2] = -J0[1] + cam.offset_y_m;
    for (int j = 0; j < 24; ++j) {
      const geo::Vec q = view * geo::vec3(posed + 3 * j) - centre;  // as render_mesh places it
      const auto xy = project_to_image({q.x, q.y, q.z}, r);
      out.joints_2d[size_t(t) * 48 + 2 * j] = float(xy[0] / (S / 2.0) - 1.0);
      out.joints_2d[size_t(t) * 48 + 2 * j + 1] = float(xy[1] / (S / 2.0) - 1.0);
    }
    float R[9];
    rot::axis_angle_to_matrix(&m.poses[size_t(t) * 72], R);
    geo::to_rows(C * geo::from_rows(R), R);  // the root's rotation seen from the camera
    rot::matrix_to_axis_angle(R, &out.motion.poses[size_t(t) * 72]);
    const geo::Vec tc = C * geo::vec3(&m.trans[3 * t]);
    for (int k = 0; k < 3; ++k) out.motion.trans[3 * t + k] = float(tc[k]);
  }
  return out;
}

}  // namespace vmp
