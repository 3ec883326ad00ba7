// SPDX-License-Identifier: MIT
// The evaluation metrics of docs/MODEL.md §7 (VIBE's protocol), on joint or vertex positions
// [frames, points, 3]; the same formulas as vmp/reference/metrics.py. Units are the inputs' (multiply
// metres by 1000 for the usual mm).
#pragma once
#include <cstddef>
#include <vector>

namespace vmp {

// Positions with the mean of points `root` (e.g. {2, 3}: LSP's hips; {0}: SMPL's pelvis) subtracted
// per frame; empty root: unchanged.
std::vector<float> root_aligned(const std::vector<float>& x, size_t frames, size_t points, const std::vector<int>& root);

// Mean over frames and points of |pred - gt| (align first with root_aligned for MPJPE).
double mean_distance(const std::vector<float>& pred, const std::vector<float>& gt, size_t frames, size_t points);
inline double mpjpe(const std::vector<float>& pred, const std::vector<float>& gt, size_t frames, size_t points,
                    const std::vector<int>& root) {
  return mean_distance(root_aligned(pred, frames, points, root), root_aligned(gt, frames, points, root), frames, points);
}
// Per frame, pred moved onto gt by the best similarity transform (scale, rotation without reflection,
// translation: Procrustes / Umeyama), then the mean distance.
double pa_mpjpe(const std::vector<float>& pred, const std::vector<float>& gt, size_t frames, size_t points);
// Acceleration error: a = x[t-1] - 2 x[t] + x[t+1] for both, mean over the frames 1..T-2 and points
// of |a_pred - a_gt| (per frame^2, no division by the frame time). 0 for fewer than 3 frames.
double accel_error(const std::vector<float>& pred, const std::vector<float>& gt, size_t frames, size_t points);
// The same of one sequence alone: mean |a| (how jittery it is).
double accel(const std::vector<float>& x, size_t frames, size_t points);
// Average pairwise distance of K samples, each flattened: mean over pairs of |x_a - x_b|.
double apd(const std::vector<std::vector<float>>& samples);

}  // namespace vmp
