// SPDX-License-Identifier: MIT
// The guard that keeps rectify from making a motion worse than it was (issue "A motion prior that
// holds", item 3). The prior decodes only what it can reconstruct; on a kind of motion it never saw
// (a dance, a hop) its reconstruction can lie far from the input, and replacing the input with it
// invents motion. The guard falls back on the input itself, lightly denoised (denoised_input). Per joint
// and frame, the squared turn between the reconstruction's rotation and the input's, averaged over
// +-smooth_s, is the reconstruction's own error plus the input's noise (both squared; the noise comes
// from the input itself: white noise moves a frame as far from its neighbours' midpoint at lag 1 as at
// lag 2, smooth motion 16 times as far at lag 2). Reconstruction and fallback are then combined as two
// independent estimates are: the fallback's share is the reconstruction's error over the sum of both
// errors, so a reconstruction within the noise is kept and one far beyond it gives way; the root
// translation follows the root's share. A clean input has no noise to remove, so wherever the prior
// differs from it the guard gives the input back.
#pragma once
#include <vector>

#include "vmp/io/motion_clip.h"

namespace vmp {

struct RectifyGuard {
  bool enabled = true;
  double smooth_s = 0.2;  // half-width of the window the gap is averaged over
};

// Each joint's white rotation noise in the motion, radians (root mean square) [24], told apart from the
// motion's own turning by the lag-1 and lag-2 distances above (0 for clips of fewer than 5 frames).
std::vector<double> rotation_noise(const MotionClip& m);

// The input denoised per joint for the guard to fall back on: passes of a [1 2 1] / 4 kernel on its
// rotations (in each frame's tangent space; the root's translation with the root), as many (0-4) as
// lower the joint's error the most by the lag-1 and lag-2 estimate of its noise and its own curvature,
// so that a clean joint is left as it is. error2: each joint's expected squared error after it.
MotionClip denoised_input(const MotionClip& m, std::vector<double>* error2 = nullptr);

// How much of the denoised input to take, [frames, 24] in [0, 1]. The clips must be of the same length.
std::vector<float> fallback_weights(const MotionClip& input, const MotionClip& rectified, const RectifyGuard& guard);

// Where the prior disagreed with the input, per frame: the root mean square over the 24 joints of the turn
// from the prior's own reconstruction to the input, in degrees (the input's noise included: a clean
// input the prior reconstructs well gives a few degrees; a motion it cannot reconstruct tens).
std::vector<float> prior_residual_deg(const MotionClip& input, const MotionClip& reconstruction);

// The rectified motion with each joint's rotation slerped towards the input's by its weight, and the
// translation by the root's; betas and gender are the rectified motion's.
MotionClip blend_towards_input(const MotionClip& input, const MotionClip& rectified, const std::vector<float>& weights);

}  // namespace vmp
