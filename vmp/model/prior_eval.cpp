// SPDX-License-Identifier: MIT
#include "vmp/model/prior_eval.h"

#include <cmath>

#include "engine/error.h"
#include "vmp/motion/clips.h"
#include "vmp/motion/metrics.h"

namespace vmp {

namespace {

// Posed without translation: the metrics compare root-aligned joints and translation-free meshes.
void posed(Model& model, const MotionClip& m, std::vector<float>& joints, std::vector<float>& verts) {
  model.pose(posing_features(m, 0, m.frames, false), m.frames, joints, verts);
}

}  // namespace

MotionErrors frame_weighted_mean(const std::vector<MotionErrors>& errors) {
  MotionErrors m;
  for (const MotionErrors& e : errors) {
    for (auto [s, x] : {std::pair<double*, double>{&m.mpjpe, e.mpjpe}, {&m.pa_mpjpe, e.pa_mpjpe}, {&m.mpvpe, e.mpvpe},
                        {&m.accel_error, e.accel_error}, {&m.accel_pred, e.accel_pred}, {&m.accel_gt, e.accel_gt}})
      *s += x * e.frames;
    m.frames += e.frames;
  }
  if (m.frames)
    for (double* s : {&m.mpjpe, &m.pa_mpjpe, &m.mpvpe, &m.accel_error, &m.accel_pred, &m.accel_gt}) *s /= m.frames;
  return m;
}

MotionErrors compare_motions(Model& model, const MotionClip& pred_in, const MotionClip& gt) {
  if (!model.body()) VMP_FAIL("compare_motions: the model has no body");
  if (gt.frames == 0 || pred_in.frames == 0) VMP_FAIL("compare_motions: a motion has no frames");
  const MotionClip pred = (pred_in.frames == gt.frames && std::fabs(pred_in.fps - gt.fps) < 1e-9)
                              ? pred_in
                              : resample(pred_in, gt.fps, gt.frames);
  const size_t T = gt.frames, V = model.body()->arrays.V;
  std::vector<float> jp, jg, vp, vg;
  posed(model, pred, jp, vp);
  posed(model, gt, jg, vg);
  auto mm = [](std::vector<float> v) {
    for (float& x : v) x *= 1000.f;
    return v;
  };
  const std::vector<float> ap = mm(root_aligned(jp, T, 24, {0})), ag = mm(root_aligned(jg, T, 24, {0}));
  MotionErrors e;
  e.frames = uint32_t(T);
  e.mpjpe = mean_distance(ap, ag, T, 24);
  e.pa_mpjpe = pa_mpjpe(ap, ag, T, 24);
  e.mpvpe = mean_distance(mm(vp), mm(vg), T, V);
  e.accel_error = accel_error(ap, ag, T, 24);
  e.accel_pred = accel(ap, T, 24);
  e.accel_gt = accel(ag, T, 24);
  return e;
}

}  // namespace vmp
