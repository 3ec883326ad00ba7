// SPDX-License-Identifier: MIT
// The landmark lifter's windows fitted to BlazePose's own image points under the prior (docs/BLAZEPOSE.md,
// "Fitting to BlazePose's image points"): each clip's latent, clip rotation and weak-perspective camera,
// as the lifter gives them, moved to put BlazePose's body points (11-32, shoulders to toes) of the
// decoded, posed body where BlazePose saw them, by Gauss-Newton (Levenberg-Marquardt). The engine has no
// autograd: the latent's Jacobian comes from forward differences, all of a clip's latent directions in
// one batch through the generator; the turn's and the camera's by hand; the normal equations on the host.
// The same steps as vmp/reference/fit_landmarks.py gauss_newton_fit.
#pragma once
#include <cstdint>
#include <vector>

#include "vmp/body/body_model.h"
#include "vmp/model/model.h"
#include "vmp/motion/posed_joints.h"

namespace vmp {

struct ImagePointFitOptions {
  uint32_t iterations = 4;     // Gauss-Newton steps a window (0: none)
  float latent_weight = 0.01f;  // of |mu - mu_lifter|^2
  // Of |cam - cam_lifter|^2, averaged over the frames: the robust loss stops pulling once a window's points are
  // all far off, and without this a Levenberg-Marquardt step could then fling the camera away (a 2,000 px error
  // in one of 119 training renders).
  float camera_weight = 1.0f;
  float scale = 0.03f;          // the robust loss's scale (Geman-McClure), in box units
  float step = 5e-2f;           // the latent's forward-difference step (smaller: the generator's float32 noise, over the step, grows)
  float damping = 1e-3f;        // Levenberg-Marquardt's starting damping, relative to the diagonal
  // The latent moves along the model's fit directions (Model::fit_directions, a few principal directions) where
  // it has them: a decode per direction a step. every_axis: along all of the latent's axes, as without them.
  bool every_axis = false;
};

// BlazePose's 33 landmarks on the body (vmp/reference/body_landmarks.py): each rides on one bone, its rest
// position a joint of the shaped body plus a fixed offset in the rest pose (metres, +x the body's left).
struct BodyLandmark {
  int bone, anchor;
  float offset[3];
};
extern const BodyLandmark kBodyLandmarkPlaces[33];

// One frame of camera-frame motion (157 floats: translation, 24 x 6D, betas) posed without translation:
// BlazePose's points `first`..`first + count - 1` [count, 3] and the rest pelvis (where the root turns).
void landmarks_on_body(const RestJoints& rest, const float* motion, uint32_t first, uint32_t count, double* points,
                       double* pelvis);

// Fits each clip of `features` [clips * frames, 198] (landmark features; clip b's first lengths[b] frames
// real) in place: mu [clips, d], orient [clips, 6], cam [clips * frames, 3]. Needs the model's body.
void fit_image_points(Model& model, const std::vector<float>& features, const Clips& clips, std::vector<float>& mu,
                      std::vector<float>& orient, std::vector<float>& cam, const ImagePointFitOptions& options = {});

}  // namespace vmp
