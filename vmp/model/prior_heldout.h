// SPDX-License-Identifier: MIT
// The motion prior measured on the clips of a `vmp dataset` split it never trained on (what `vmp eval
// --dataset` prints and the README's held-out table is): per source, clean reconstruction (encode the
// mean, decode), rectify of a noisy copy beside the noisy copy itself, the diversity of samples, and an
// interpolation between two held-out clips.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "vmp/model/prior_eval.h"
#include "vmp/model/prior_tools.h"

namespace vmp {

// The README's noise model (vmp/reference/noisy_motion.py's): Gaussian noise of std `rot` radians on
// every axis-angle component of every joint and `trans` metres on the translation, seeded.
struct MotionNoise {
  double rot = 0.1, trans = 0.02;
  uint64_t seed = 0;
};
MotionClip with_noise(const MotionClip& m, const MotionNoise& noise);

struct HeldoutOptions {
  std::string split = "validation";
  MotionNoise noise;            // the seed is mixed with each clip's index
  WindowOptions window;
  uint32_t samples = 16;        // for APD and the sample pictures
  uint64_t sample_seed = 0;
  uint32_t interpolation_steps = 6;
  std::function<void(size_t done, size_t total)> progress;
};

struct HeldoutRow {
  std::string source;  // the dataset's group, or "all"
  uint32_t clips = 0;
  double minutes = 0;
  MotionErrors reconstructed, noisy, rectified;  // each against the clean clip, frame-weighted
  MotionErrors smoothed;  // the rectify guard's fallback alone (denoised_input of the noisy clip): the baseline
  uint32_t worse = 0;      // clips whose rectified MPJPE is above their noisy input's
  double worst_ratio = 0;  // the largest rectified / noisy MPJPE of one clip
};

struct HeldoutReport {
  std::vector<HeldoutRow> rows;  // one per source (sorted), then "all"
  std::vector<HeldoutRow> kind_rows;  // one per kind of motion (motion_kinds() order; `source` holds the kind)
  // Diversity (DLow's APD: the mean over pairs of the distance between whole flattened sequences of
  // SMPL's 24 joints, pelvis-aligned, in metres) of `samples` decoded from N(0, I), and of as many
  // real windows of the same length (the first frames of held-out clips, at canonical heading).
  double apd_samples = 0, apd_heldout = 0;
  double accel_samples = 0, accel_heldout = 0;  // their mean |acceleration|, mm / frame^2
  std::vector<MotionClip> samples;
  // Interpolation from the first held-out clip of one source to that of the next source.
  std::string interpolation_from, interpolation_to;
  std::vector<MotionClip> interpolation;
  double accel_interpolation = 0, accel_ends = 0;  // mean |acceleration| along the path, and of the two clean ends
};

// Throws engine::Error for a folder without a dataset.json, a split with no clips, or a model without a
// motion encoder, generator and body.
HeldoutReport evaluate_prior_heldout(Model& model, const std::string& dataset_dir, const HeldoutOptions& options);

}  // namespace vmp
