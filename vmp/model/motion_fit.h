// SPDX-License-Identifier: MIT
// The prior's latent fitted to a motion (docs/MODEL.md, "Rectify"): the motion encoder's mean is a guess, and
// on motions unlike most of its training data it is a poor one (the generator can make a closer motion than the
// encoder finds: HDM05's validation clips 85.2 mm reconstructed from the encoder's mean, 58.7 mm after this
// fit's default steps, docs/TRAINING.md). Each window's latent, from the encoder's mean, moves to put the
// decoded motion's joints where the given motion's are, under the prior's N(0, I): Gauss-Newton
// (Levenberg-Marquardt) with the latent's Jacobian by forward differences along the model's fit directions,
// all of them in one batch through the generator, and between those Jacobians Broyden's secant update of the
// last; the normal equations on the host. The same steps as vmp/reference/fit_motion.py
// gauss_newton_motion_fit.
#pragma once
#include <cstdint>
#include <vector>

#include "vmp/model/model.h"

namespace vmp {

struct MotionFitOptions {
  uint32_t iterations = 12;     // Gauss-Newton steps a window (0: the encoder's mean as it is)
  // The Jacobian by forward differences (K decodes a window) every this many steps; the steps between update it
  // by Broyden's secant from each trial (one decode a trial). 1: forward differences every step. 12 steps with
  // a fresh Jacobian every 3 cost about what 4 plain steps did and come closer (docs/MODEL.md §10).
  uint32_t jacobian_every = 3;
  // Of |z|^2 (the prior's N(0, I)) against the mean over frames of the squared joint and translation error (m^2).
  float latent_weight = 3e-5f;
  // Of each joint's rotation matrix against the motion's (|R - R_input|_F^2, 2 theta^2 for a small turn theta),
  // beside the joints' positions: the hands', feet's and head's own turns move no joint, and without this the fit
  // leaves them wherever the latent puts them.
  float rotation_weight = 0.01f;
  float step = 5e-2f;           // the latent's forward-difference step
  float damping = 1e-3f;        // Levenberg-Marquardt's starting damping, relative to the diagonal
  bool every_axis = false;      // along every latent axis, not the model's fit directions
};

// The objective's residual of one frame: the joints posed without translation, pelvis-aligned (23 x 3, the
// shape the target's), the translation (3), then sqrt(rotation_weight) times each joint's rotation matrix
// (24 x 9). Both rows are 157 features.
constexpr uint32_t kMotionFitResiduals = 23 * 3 + 3 + 24 * 9;

// Fits mu [clips, d] (the encoder's mean) in place so that the windows decode to `target` [clips * frames, 157]
// (each window's first lengths[b] frames real; at canonical heading, translation relative to the first frame, as
// the prior sees them). Needs the model's body and generator.
void fit_motion_latents(Model& model, const std::vector<float>& target, const Clips& clips, std::vector<float>& mu,
                        const MotionFitOptions& options = {});
// The fit's objective of each window at latents mu [clips, d] (what each accepted step lowers).
std::vector<double> motion_fit_objective(Model& model, const std::vector<float>& target, const Clips& clips,
                                         const std::vector<float>& mu, const MotionFitOptions& options = {});

}  // namespace vmp
