// SPDX-License-Identifier: MIT
// What the motion prior does with whole motions (docs/MODEL.md, paper Fig. 4-6), on a vmp::Model with
// a motion encoder and generator: rectify (encode and decode again, window by window), sample (decode
// random latents) and interpolate (decode a path between two encoded clips).
#pragma once
#include <cstdint>
#include <vector>

#include "vmp/model/model.h"
#include "vmp/model/motion_fit.h"
#include "vmp/motion/clips.h"
#include "vmp/motion/rectify_guard.h"

namespace vmp {

struct WindowOptions {
  uint32_t window = 0;      // frames per window at the model's rate; 0: the config's frames
  uint32_t overlap = 0;     // 0: a quarter of the window
  double model_fps = 25;    // the rate the prior was trained at: motions are resampled to it and back
  RectifyGuard guard;       // rectify: give the input back where the prior cannot reconstruct it
  MotionFitOptions fit;     // each window's latent fitted to the motion, from the encoder's mean (iterations 0: not)
};

// The motion encoded into the latent space (z = mu, then fitted to the window: options.fit,
// vmp/model/motion_fit.h) and decoded, window by window, blended, at the
// input's frame rate and frame count, then guarded (options.guard, vmp/motion/rectify_guard.h): where
// the reconstruction lies far beyond the input's own noise from it, the input is kept. Each window
// keeps the input's translation at its first frame (the prior's translation is relative to it);
// betas and gender are the input's.
// residual: filled, when given, with what the output's readers see of the guard, one value per frame.
struct RectifyResidual {
  std::vector<float> prior_residual_deg;  // prior_residual_deg() of the prior's reconstruction
  std::vector<float> fallback;            // the guard's mean share of the input over the joints, [0, 1]
};
MotionClip rectify_motion(Model& model, const MotionClip& in, const WindowOptions& options,
                          RectifyResidual* residual = nullptr);

// The latent mean of the motion's first `frames` frames at model_fps, at canonical heading (as the
// prior was trained).
std::vector<float> encode_start(Model& model, const MotionClip& m, uint32_t frames, double model_fps = 25);

// n motions of `frames` frames at model_fps decoded from z ~ N(0, I) (seeded: the same seed, the same motions).
std::vector<MotionClip> sample_motions(Model& model, uint32_t n, uint32_t frames, uint64_t seed, double model_fps = 25);

// `steps` >= 2 motions from a's latent to b's (z linearly interpolated), each `frames` frames at
// model_fps; a and b are encoded from their first `frames` frames (at model_fps).
std::vector<MotionClip> interpolate_motions(Model& model, const MotionClip& a, const MotionClip& b, uint32_t steps,
                                            uint32_t frames, double model_fps = 25);

}  // namespace vmp
