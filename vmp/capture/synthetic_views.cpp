// SPDX-License-Identifier: MIT
#include "vmp/capture/synthetic_views.h"

#include <cmath>

#include "engine/error.h"
#include "vmp/capture/render.h"
#include "vmp/math/geometry.h"
#include "vmp/math/rotations.h"
#include "vmp/motion/clips.h"

namespace vmp {

SyntheticView render_view(Model& model, const MotionClip& m, const ViewOptions& o) {
  if (!model.body() || model.body()->faces.empty()) VMP_FAIL("render_view: the body model has no faces to draw");
  if (m.frames == 0) VMP_FAIL("render_view: the motion has no frames");
  const uint32_t T = m.frames, V = model.body()->arrays.V, S = o.size;
  // Posed without translation: the crop follows the pelvis, so the translation only matters as a label.
  std::vector<float> joints, verts;
  model.pose(posing_features(m, 0, T, false), T, joints, verts);

  const geo::Mat Ry = geo::yaw_rotation(glm::radians(double(o.yaw_deg)));
  const geo::Mat Rx180 = geo::rows({1, 0, 0}, {0, -1, 0}, {0, 0, -1});
  const geo::Mat C = Rx180 * Ry;  // world (y up) -> camera (y down)
  SyntheticView out;
  out.frames = T, out.size = S;
  out.images.resize(size_t(T) * S * S * 3);
  out.joints_2d.resize(size_t(T) * 48);
  out.cam.resize(size_t(T) * 3);
  out.motion = m;
  const float scale = 2.f / o.view_height_m;
  const std::vector<float> J0 = rest_joints_of(*model.body(), m.betas);
  std::vector<float> turned(size_t(V) * 3);
  for (uint32_t t = 0; t < T; ++t) {
    // The image: the mesh turned by Ry, drawn y-up (the renderer flips y), centred on the pelvis.
    const float* p = &verts[size_t(t) * V * 3];
    for (uint32_t v = 0; v < V; ++v) {
      const geo::Vec w = Ry * geo::vec3(p + 3 * v);
      for (int k = 0; k < 3; ++k) turned[3 * v + k] = float(w[k]);
    }
    const float* posed = &joints[size_t(t) * 72];
    const geo::Vec pelvis = Ry * geo::vec3(posed);
    RenderOptions r;
    r.width = r.height = int(S);
    r.view_height_m = o.view_height_m;
    r.center_x = float(pelvis[0]), r.center_y = float(pelvis[1]), r.yaw_deg = 0;
    const std::vector<uint8_t> img = render_mesh(turned.data(), V, model.body()->faces, r);
    std::copy(img.begin(), img.end(), out.images.begin() + size_t(t) * S * S * 3);
    // The labels, in the camera frame.
    const geo::Vec pc = C * geo::vec3(posed);
    // Posed from the camera-frame label without translation the pelvis sits at the rest pelvis J0
    // (the root turns about it), so the camera that centres it is [s, -J0x, -J0y].
    out.cam[3 * t] = scale, out.cam[3 * t + 1] = -J0[0], out.cam[3 * t + 2] = -J0[1];
    for (int j = 0; j < 24; ++j) {
      const geo::Vec x = C * geo::vec3(posed + 3 * j);
      out.joints_2d[size_t(t) * 48 + 2 * j] = float(scale * (x[0] - pc[0]));
      out.joints_2d[size_t(t) * 48 + 2 * j + 1] = float(scale * (x[1] - pc[1]));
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
