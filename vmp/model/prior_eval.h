// SPDX-License-Identifier: MIT
// Two motions compared through a body model with the metrics of vmp/motion/metrics.h, in millimetres: what
// `vmp eval` prints and what the rectify figures in the README are.
#pragma once
#include <vector>

#include "vmp/io/motion_clip.h"
#include "vmp/model/model.h"

namespace vmp {

struct MotionErrors {
  double mpjpe = 0;        // SMPL's 24 joints, pelvis-aligned
  double pa_mpjpe = 0;     // the same after a per-frame similarity transform
  double mpvpe = 0;        // mesh vertices, both posed without translation
  double accel_error = 0;  // 24 joints, pelvis-aligned, mm / frame^2
  double accel_pred = 0, accel_gt = 0;  // each one's own mean |acceleration|
  uint32_t frames = 0;
};

// The frame-weighted mean of several motions' errors (frames: their sum).
MotionErrors frame_weighted_mean(const std::vector<MotionErrors>& errors);

// pred is resampled to gt's frame rate and frame count first if they differ. `model` needs a body.
MotionErrors compare_motions(Model& model, const MotionClip& pred, const MotionClip& gt);

}  // namespace vmp
