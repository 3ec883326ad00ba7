// SPDX-License-Identifier: MIT
#include "vmp/model/prior_heldout.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <random>

#include "engine/error.h"
#include "vmp/motion/dataset.h"
#include "vmp/motion/metrics.h"
#include "vmp/motion/motion_kind.h"

namespace vmp {

namespace {

// Joints [frames, 24, 3] in mm, pelvis-aligned, of a motion posed without translation.
std::vector<float> aligned_joints_mm(Model& model, const MotionClip& m) {
  std::vector<float> joints, verts;
  model.pose(posing_features(m, 0, m.frames, false), m.frames, joints, verts);
  std::vector<float> a = root_aligned(joints, m.frames, 24, {0});
  for (float& x : a) x *= 1000.f;
  return a;
}

// The motion's first `frames` frames at canonical heading (as the prior makes its samples).
MotionClip canonical_start(const MotionClip& m, uint32_t frames) {
  const uint32_t n = std::min(frames, m.frames);
  std::vector<float> f = motion_features(m, 0, n);
  turn_features(f, n, -canonical_heading(f));
  MotionClip c = motion_from_features(f, n, m.fps);
  c.betas = m.betas;
  return c;
}

// DLow's APD in metres over equally long motions, and their mean |acceleration| in mm / frame^2.
std::pair<double, double> diversity(Model& model, const std::vector<MotionClip>& clips) {
  std::vector<std::vector<float>> flat;
  double acc = 0;
  for (const MotionClip& c : clips) {
    flat.push_back(aligned_joints_mm(model, c));
    acc += accel(flat.back(), c.frames, 24);
  }
  // APD is linear in the scale: the mm figure over 1000 is the metre one.
  return {clips.size() > 1 ? apd(flat) / 1000 : 0.0, clips.empty() ? 0.0 : acc / double(clips.size())};
}

}  // namespace

MotionClip with_noise(const MotionClip& m, const MotionNoise& noise) {
  MotionClip out = m;
  std::mt19937_64 rng(noise.seed);
  std::normal_distribution<double> rot(0, noise.rot), trans(0, noise.trans);
  if (noise.rot > 0)
    for (float& x : out.poses) x += float(rot(rng));
  if (noise.trans > 0)
    for (float& x : out.trans) x += float(trans(rng));
  return out;
}

HeldoutReport evaluate_prior_heldout(Model& model, const std::string& dataset_dir, const HeldoutOptions& o) {
  if (!model.has_stage("motion_encoder") || !model.has_stage("motion_generator") || !model.body())
    VMP_FAIL("the held-out evaluation needs a motion encoder, a generator and a body");
  const DatasetIndex index = read_dataset_index(dataset_dir);
  std::vector<DatasetClip> clips;
  for (const DatasetClip& c : index.clips)
    if (c.split == o.split) clips.push_back(c);
  if (clips.empty()) VMP_FAIL("'" + dataset_dir + "' has no clips in its '" + o.split + "' split");
  std::stable_sort(clips.begin(), clips.end(), [](const DatasetClip& a, const DatasetClip& b) { return a.group < b.group; });

  struct Sums {
    uint32_t clips = 0;
    double minutes = 0;
    std::vector<MotionErrors> recon, noisy, rect, smooth;
  };
  std::map<std::string, Sums> by_source, by_kind;
  Sums all;
  std::map<std::string, MotionClip> first_of_source;
  std::vector<MotionClip> real_windows;
  const uint32_t W = model.motion_config().frames;
  for (size_t i = 0; i < clips.size(); ++i) {
    const DatasetClip& c = clips[i];
    const std::string path = (std::filesystem::path(dataset_dir) / c.file).string();
    const MotionClip clean = load_motion(path, *model.body());
    MotionNoise noise = o.noise;
    noise.seed = o.noise.seed * 1000003u + i;
    const MotionClip noisy = with_noise(clean, noise);
    WindowOptions prior_alone = o.window;  // the reconstruction measures the prior, not the guard's fallback
    prior_alone.guard.enabled = false;
    const MotionErrors recon = compare_motions(model, rectify_motion(model, clean, prior_alone), clean);
    const MotionErrors before = compare_motions(model, noisy, clean);
    const MotionErrors after = compare_motions(model, rectify_motion(model, noisy, o.window), clean);
    const MotionErrors smoothed = compare_motions(model, denoised_input(noisy), clean);
    for (Sums* s : {&by_source[c.group], &by_kind[c.kind.empty() ? "other" : c.kind], &all}) {
      s->clips += 1;
      s->minutes += clean.frames / clean.fps / 60;
      s->recon.push_back(recon);
      s->noisy.push_back(before);
      s->rect.push_back(after);
      s->smooth.push_back(smoothed);
    }
    if (!first_of_source.count(c.group)) first_of_source[c.group] = clean;
    if (real_windows.size() < o.samples && clean.frames >= W) real_windows.push_back(canonical_start(clean, W));
    if (o.progress) o.progress(i + 1, clips.size());
  }
  HeldoutReport r;
  auto row = [](const std::string& name, const Sums& s) {
    HeldoutRow w{name, s.clips, s.minutes, frame_weighted_mean(s.recon), frame_weighted_mean(s.noisy),
                 frame_weighted_mean(s.rect), frame_weighted_mean(s.smooth)};
    for (size_t k = 0; k < s.rect.size(); ++k) {
      w.worse += s.rect[k].mpjpe > s.noisy[k].mpjpe;
      if (s.noisy[k].mpjpe > 0) w.worst_ratio = std::max(w.worst_ratio, s.rect[k].mpjpe / s.noisy[k].mpjpe);
    }
    return w;
  };
  for (const auto& [name, s] : by_source) r.rows.push_back(row(name, s));
  r.rows.push_back(row("all", all));
  for (const std::string& kind : motion_kinds())
    if (by_kind.count(kind)) r.kind_rows.push_back(row(kind, by_kind[kind]));

  r.samples = sample_motions(model, o.samples, W, o.sample_seed, o.window.model_fps);
  std::tie(r.apd_samples, r.accel_samples) = diversity(model, r.samples);
  std::tie(r.apd_heldout, r.accel_heldout) = diversity(model, real_windows);

  // Between two sources where there are two, else between the first two clips.
  MotionClip a = first_of_source.begin()->second, b;
  r.interpolation_from = first_of_source.begin()->first;
  if (first_of_source.size() > 1) {
    r.interpolation_to = std::next(first_of_source.begin())->first;
    b = std::next(first_of_source.begin())->second;
  } else {
    r.interpolation_to = r.interpolation_from;
    b = clips.size() > 1 ? load_motion((std::filesystem::path(dataset_dir) / clips[1].file).string(), *model.body()) : a;
  }
  r.interpolation = interpolate_motions(model, a, b, std::max(2u, o.interpolation_steps), W, o.window.model_fps);
  r.accel_interpolation = diversity(model, r.interpolation).second;
  r.accel_ends = diversity(model, {canonical_start(resample(a, o.window.model_fps), W),
                                   canonical_start(resample(b, o.window.model_fps), W)}).second;
  return r;
}

}  // namespace vmp
