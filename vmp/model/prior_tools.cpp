// SPDX-License-Identifier: MIT
#include "vmp/model/prior_tools.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "engine/error.h"
#include "vmp/motion/clip_windows.h"

namespace vmp {

namespace {

// Features of a clip's first `frames` frames padded with zeros to `frames`, and its real length.
std::vector<float> padded_features(const MotionClip& m, uint32_t first, uint32_t length, uint32_t frames) {
  std::vector<float> f = motion_features(m, first, length);
  f.resize(size_t(frames) * kMotionFeatures, 0.f);
  return f;
}

MotionClip finished(const std::vector<float>& features, uint32_t frames, double fps) {
  return motion_from_features(std::vector<float>(features.begin(), features.begin() + size_t(frames) * kMotionFeatures), frames, fps);
}

}  // namespace

MotionClip rectify_motion(Model& model, const MotionClip& in, const WindowOptions& o, RectifyResidual* residual) {
  if (in.frames == 0) VMP_FAIL("rectify: the motion has no frames");
  const uint32_t W = o.window ? o.window : model.motion_config().frames;
  const uint32_t overlap = o.overlap ? o.overlap : W / 4;
  // Cover the whole duration at the model's rate (the last frame may lie a little past the end).
  const double duration = (in.frames - 1) / in.fps;
  const MotionClip slow = resample(in, o.model_fps, uint32_t(std::ceil(duration * o.model_fps - 1e-6)) + 1);
  WindowBlender blend(slow.frames, kMotionFeatures, 0);
  const std::vector<Window> windows = plan_windows(slow.frames, W, overlap);
  // Windows go through the prior a few at a time: one batch through the encoder, the fit and the generator.
  constexpr size_t kBatch = 8;
  for (size_t first = 0; first < windows.size(); first += kBatch) {
    const size_t count = std::min(kBatch, windows.size() - first);
    Clips batch{uint32_t(count), W, {}};
    std::vector<float> in_windows;
    std::vector<double> headings;
    for (size_t i = first; i < first + count; ++i) {
      const Window& w = windows[i];
      std::vector<float> in_window = padded_features(slow, w.first, w.length, W);
      headings.push_back(canonical_heading(in_window));
      turn_features(in_window, w.length, -headings.back());  // the prior sees every window facing +z
      in_windows.insert(in_windows.end(), in_window.begin(), in_window.end());
      batch.lengths.push_back(w.length);
    }
    Latent z = model.encode_motion(in_windows, batch);
    fit_motion_latents(model, in_windows, batch, z.mu, o.fit);
    const std::vector<float> decoded = model.decode(z.mu, batch);
    for (size_t i = 0; i < count; ++i) {
      const Window& w = windows[first + i];
      const auto begin = decoded.begin() + long(i * W * kMotionFeatures);
      std::vector<float> rows(begin, begin + long(size_t(w.length) * kMotionFeatures));
      turn_features(rows, w.length, headings[i]);
      for (uint32_t t = 0; t < w.length; ++t)
        for (int k = 0; k < 3; ++k) rows[size_t(t) * kMotionFeatures + k] += slow.trans[size_t(w.first) * 3 + k];
      blend.add(w, std::move(rows), overlap, false);
    }
  }
  MotionClip out = resample(motion_from_features(blend.result(), slow.frames, o.model_fps), in.fps, in.frames);
  out.betas = in.betas;
  out.gender = in.gender;
  if (residual) residual->prior_residual_deg = prior_residual_deg(in, out);
  std::vector<float> weights;
  if (o.guard.enabled) {
    weights = fallback_weights(in, out, o.guard);
    out = blend_towards_input(denoised_input(in), out, weights);
  }
  if (residual) {
    residual->fallback.assign(in.frames, 0.f);
    for (size_t i = 0; i < weights.size(); ++i) residual->fallback[i / 24] += weights[i] / 24;
  }
  return out;
}

std::vector<MotionClip> sample_motions(Model& model, uint32_t n, uint32_t frames, uint64_t seed, double fps) {
  if (n == 0 || frames == 0) VMP_FAIL("sample: ask for at least one motion of at least one frame");
  const uint32_t d = model.motion_config().d_model;
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal(0.f, 1.f);
  std::vector<float> z(size_t(n) * d);
  for (float& x : z) x = normal(rng);
  const std::vector<float> motion = model.decode(z, Clips{n, frames, {}});
  std::vector<MotionClip> out;
  for (uint32_t i = 0; i < n; ++i) {
    const auto first = motion.begin() + size_t(i) * frames * kMotionFeatures;
    out.push_back(finished(std::vector<float>(first, first + size_t(frames) * kMotionFeatures), frames, fps));
  }
  return out;
}

std::vector<float> encode_start(Model& model, const MotionClip& m, uint32_t frames, double fps) {
  const MotionClip slow = resample(m, fps, 0);
  const uint32_t len = std::min(frames, slow.frames);
  std::vector<float> f = padded_features(slow, 0, len, frames);
  turn_features(f, len, -canonical_heading(f));
  return model.encode_motion(f, Clips{1, frames, {len}}).mu;
}

std::vector<MotionClip> interpolate_motions(Model& model, const MotionClip& a, const MotionClip& b, uint32_t steps,
                                            uint32_t frames, double fps) {
  if (steps < 2) VMP_FAIL("interpolate: at least 2 steps (the two ends)");
  const std::vector<float> za = encode_start(model, a, frames, fps), zb = encode_start(model, b, frames, fps);
  std::vector<MotionClip> out;
  for (uint32_t k = 0; k < steps; ++k) {
    const float t = float(k) / float(steps - 1);
    std::vector<float> z(za.size());
    for (size_t i = 0; i < z.size(); ++i) z[i] = (1 - t) * za[i] + t * zb[i];
    out.push_back(finished(model.decode(z, Clips{1, frames, {}}), frames, fps));
  }
  return out;
}

}  // namespace vmp
