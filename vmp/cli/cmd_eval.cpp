// SPDX-License-Identifier: MIT
// vmp eval PRED GT: the metrics between two motion files, or between same-named files of two folders.
// vmp eval --dataset DIR: the motion prior on a dataset's held-out clips, per source (vmp/model/prior_heldout.h).
// vmp eval --capture motion.json --labels LABELS.json: a capture against the true joints of its video.
#include <algorithm>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <sstream>

#include <nlohmann/json.hpp>

#include "engine/error.h"
#include "vmp/capture/motion_pictures.h"
#include "vmp/cli/commands.h"
#include "vmp/cli/common.h"
#include "vmp/io/atomic_file.h"
#include "vmp/io/json_file.h"
#include "vmp/model/prior_eval.h"
#include "vmp/model/prior_heldout.h"
#include "vmp/math/geometry.h"
#include "vmp/motion/clips.h"
#include "vmp/motion/metrics.h"

namespace vmp::cli {

namespace {

struct EvalArgs {
  CommonOptions common;
  std::string pred, gt;
  std::string dataset, report, pictures;
  std::string capture, labels;
  HeldoutOptions heldout;
};

void print_row(const std::string& name, const MotionErrors& e) {
  std::printf("%-28s %6u %9.2f %9.2f %9.2f %9.2f %9.2f %9.2f\n", name.c_str(), e.frames, e.mpjpe, e.pa_mpjpe, e.mpvpe,
              e.accel_error, e.accel_pred, e.accel_gt);
}

int run_pairs(EvalArgs& a) {
  namespace fs = std::filesystem;
  if (a.pred.empty() || a.gt.empty()) VMP_FAIL("give PRED and GT (motion files or folders), or --dataset DIR");
  std::vector<std::pair<std::string, std::string>> pairs;
  std::error_code ec;
  if (fs::is_directory(a.pred, ec) && fs::is_directory(a.gt, ec)) {
    for (const auto& e : fs::directory_iterator(a.gt, ec)) {
      const std::string x = e.path().extension().string();
      if (x != ".npz" && x != ".bvh") continue;
      const fs::path p = fs::path(a.pred) / e.path().filename();
      if (!fs::exists(p, ec)) VMP_FAIL("'" + p.string() + "' is missing: every ground-truth file needs a prediction of the same name");
      pairs.emplace_back(p.string(), e.path().string());
    }
    std::sort(pairs.begin(), pairs.end());
    if (pairs.empty()) VMP_FAIL("'" + a.gt + "' holds no .npz or .bvh motions");
  } else {
    pairs.emplace_back(a.pred, a.gt);
  }
  auto device = open_device(a.common);
  Model model(*device, ModelSources{});
  model.set_body(open_body(a.common));
  std::printf("%-28s %6s %9s %9s %9s %9s %9s %9s\n", "motion (errors in mm)", "frames", "MPJPE", "PA-MPJPE", "MPVPE",
              "accel-err", "accel", "accel-gt");
  std::vector<MotionErrors> all;
  for (const auto& [p, g] : pairs) {
    all.push_back(compare_motions(model, load_motion(p, *model.body()), load_motion(g, *model.body())));
    print_row(fs::path(g).filename().string(), all.back());
  }
  if (pairs.size() > 1) print_row("all (frame-weighted)", frame_weighted_mean(all));
  std::printf("joints: SMPL's 24, pelvis-aligned; MPVPE on meshes posed without translation; accel in mm/frame^2\n");
  check_validation(*device);
  return 0;
}

nlohmann::json read_json(const std::string& path, const std::string& format) {
  const nlohmann::json j = parse_json(read_text_file(path, "'" + path + "'"), path);
  if (!j.is_object() || j.value("format", "") != format) VMP_FAIL("'" + path + "' is not a '" + format + "' file");
  return j;
}

geo::Mat rotation_of(const nlohmann::json& rows, const std::string& what) {
  if (!rows.is_array() || rows.size() != 3) VMP_FAIL(what + ": camera_rotation must be 3 rows of 3");
  geo::Vec r[3];
  for (int i = 0; i < 3; ++i) {
    if (!rows[i].is_array() || rows[i].size() != 3) VMP_FAIL(what + ": camera_rotation must be 3 rows of 3");
    r[i] = geo::Vec(rows[i][0].get<double>(), rows[i][1].get<double>(), rows[i][2].get<double>());
  }
  return geo::rows(r[0], r[1], r[2]);
}

// A frame's 24 points of `key` as [24 * dims] floats.
void points_of(const nlohmann::json& frame, const char* key, int dims, const std::string& what, std::vector<float>& out) {
  const auto& p = frame.at(key);
  if (!p.is_array() || p.size() != 24) VMP_FAIL(what + ": '" + key + "' must hold 24 joints");
  for (const auto& q : p) {
    if (!q.is_array() || int(q.size()) != dims) VMP_FAIL(what + ": a joint of '" + key + "' must have " + std::to_string(dims) + " numbers");
    for (int k = 0; k < dims; ++k) out.push_back(q[k].get<float>());
  }
}

// vmp eval --capture OUT/motion.json --labels LABELS.json: a capture against the true joints of the
// video it was made from (`vmp render --labels`), both in the camera frame.
int run_capture_accuracy(const EvalArgs& a) {
  if (!a.pred.empty() || !a.gt.empty() || !a.dataset.empty()) VMP_FAIL("--capture and --labels take no PRED, GT or --dataset");
  if (a.capture.empty() || a.labels.empty()) VMP_FAIL("give both --capture (a capture's motion.json) and --labels");
  try {
    const nlohmann::json cap = read_json(a.capture, "vmp capture 1"), lab = read_json(a.labels, "vmp labels 1");
    const size_t T = cap.at("per_frame").size();
    if (lab.at("per_frame").size() != T)
      VMP_FAIL("the capture has " + std::to_string(T) + " frames, the labels " + std::to_string(lab.at("per_frame").size()));
    if (T == 0) VMP_FAIL("the capture has no frames");
    const geo::Mat to_camera = rotation_of(cap.at("camera_rotation"), a.capture);
    std::vector<float> got, want, got2, want2;
    for (size_t t = 0; t < T; ++t) {
      std::vector<float> world;
      points_of(cap["per_frame"][t], "joints_3d", 3, a.capture, world);
      for (int j = 0; j < 24; ++j) {  // the captured joints turned into the camera frame
        const geo::Vec c = to_camera * geo::vec3(&world[3 * j]);
        got.insert(got.end(), {float(c.x), float(c.y), float(c.z)});
      }
      points_of(lab["per_frame"][t], "joints_3d_camera", 3, a.labels, want);
      points_of(cap["per_frame"][t], "joints_2d", 2, a.capture, got2);
      points_of(lab["per_frame"][t], "joints_2d", 2, a.labels, want2);
    }
    double px = 0;
    for (size_t i = 0; i < got2.size(); i += 2) px += std::hypot(got2[i] - want2[i], got2[i + 1] - want2[i + 1]);
    px /= double(got2.size() / 2);
    std::printf("capture %s against %s (%zu frames, SMPL's 24 joints in the camera frame):\n", a.capture.c_str(),
                a.labels.c_str(), T);
    std::printf("  MPJPE %.1f mm (pelvis-aligned), PA-MPJPE %.1f mm, 2-D %.1f px\n", 1000 * mpjpe(got, want, T, 24, {0}),
                1000 * pa_mpjpe(got, want, T, 24), px);
  } catch (const nlohmann::json::exception& e) {
    VMP_FAIL(std::string("a capture or labels file lacks what it should hold: ") + e.what());
  }
  return 0;
}

// The held-out report as a Markdown table (what the README carries).
std::string fit_description(const WindowOptions& w) {
  if (!w.fit.iterations) return "the encoder's mean (--fit 0)";
  std::string s = "fitted to the motion in " + std::to_string(w.fit.iterations) + " Gauss-Newton steps (--fit)";
  if (w.fit.jacobian_every > 1)
    s += ", the Jacobian by forward differences every " + std::to_string(w.fit.jacobian_every) +
         " steps and Broyden's updates between";
  return s;
}

std::string markdown(const HeldoutReport& r, const EvalArgs& a) {
  const std::string fit = fit_description(a.heldout.window);
  std::ostringstream s;
  char buf[512];
  for (const auto* table : {&r.rows, &r.kind_rows}) {
    s << (table == &r.rows ? "| source" : "\n| kind") << " | clips | minutes | recon MPJPE | recon PA-MPJPE | recon MPVPE | noisy MPJPE | "
         "rectified MPJPE | ratio | noisy accel err | rectified accel err | ratio | smoothed MPJPE | smoothed accel err | "
         "clips worse than input | worst clip ratio |\n"
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const HeldoutRow& w : *table) {
      std::snprintf(buf, sizeof buf,
                    "| %s | %u | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.2f | %.1f | %.1f | %.3f | %.1f | %.1f | %u | %.2f |\n",
                    w.source == "all" ? "**all**" : w.source.c_str(), w.clips, w.minutes, w.reconstructed.mpjpe,
                    w.reconstructed.pa_mpjpe, w.reconstructed.mpvpe, w.noisy.mpjpe, w.rectified.mpjpe,
                    w.rectified.mpjpe / w.noisy.mpjpe, w.noisy.accel_error, w.rectified.accel_error,
                    w.rectified.accel_error / w.noisy.accel_error, w.smoothed.mpjpe, w.smoothed.accel_error, w.worse,
                    w.worst_ratio);
      s << buf;
    }
  }
  s << "| *seed paper's VAE on AMASS (Table 3), clean reconstruction* | | | *42.1* | *31.6* | *49.4* | | | | | | | | | | |\n";
  std::snprintf(buf, sizeof buf,
                "\nRectify %s, each window's latent %s. Noise: %.3g rad on every axis-angle component, %.3g m on the translation (seed %llu). Samples: %u of %u "
                "frames, APD %.2f m (held-out windows: %.2f m), mean |accel| %.1f mm/frame^2 (held-out: %.1f). "
                "Interpolation %s -> %s, %zu steps: mean |accel| %.1f mm/frame^2 (its clean ends: %.1f).\n",
                a.heldout.window.guard.enabled ? "guarded (vmp/motion/rectify_guard.h)" : "by the prior alone (--no-guard)",
                fit.c_str(), a.heldout.noise.rot, a.heldout.noise.trans, static_cast<unsigned long long>(a.heldout.noise.seed), a.heldout.samples,
                r.samples.empty() ? 0u : r.samples[0].frames, r.apd_samples, r.apd_heldout, r.accel_samples, r.accel_heldout,
                r.interpolation_from.c_str(), r.interpolation_to.c_str(), r.interpolation.size(), r.accel_interpolation,
                r.accel_ends);
  s << buf;
  return s.str();
}

int run_heldout(EvalArgs& a) {
  if (!a.pred.empty() || !a.gt.empty()) VMP_FAIL("--dataset evaluates the prior on the dataset: give no PRED or GT with it");
  if (!a.pictures.empty()) check_output_folder(a.pictures);
  auto device = open_device(a.common);
  std::string describe;
  auto model = open_model(*device, a.common, &describe, DefaultModel::prior);
  require_prior(*model, a.common.model, true);
  ProgressLine progress(a.common.quiet);
  a.heldout.progress = [&](size_t done, size_t total) { progress.update("evaluating", done, total, "clips"); };
  const HeldoutReport r = evaluate_prior_heldout(*model, a.dataset, a.heldout);
  progress.done();
  std::printf("%s on the '%s' split of %s (errors in mm against the clean clips; accel in mm/frame^2; rectify %s; the "
              "latent %s)\n",
              describe.c_str(), a.heldout.split.c_str(), a.dataset.c_str(),
              a.heldout.window.guard.enabled ? "guarded" : "without the guard", fit_description(a.heldout.window).c_str());
  std::printf("%-14s %5s %7s | %-27s | %-17s | %-17s | %-17s | %-17s\n", "", "", "", "reconstruction (clean in)", "noisy input",
              "rectified", "rectified/noisy", "smoothed alone");
  for (const auto* table : {&r.rows, &r.kind_rows}) {
    std::printf("%-17s %5s %7s | %8s %9s %8s | %8s %8s | %8s %8s | %8s %8s | %8s %8s | %6s %6s\n",
                table == &r.rows ? "source" : "kind", "clips", "minutes", "MPJPE", "PA-MPJPE", "MPVPE", "MPJPE", "accel",
                "MPJPE", "accel", "MPJPE", "accel", "MPJPE", "accel", "worse", "worst");
    for (const HeldoutRow& w : *table)
      std::printf("%-17s %5u %7.1f | %8.1f %9.1f %8.1f | %8.1f %8.1f | %8.1f %8.1f | %8.2f %8.3f | %8.1f %8.1f | %6u %6.2f\n",
                  w.source.c_str(), w.clips, w.minutes, w.reconstructed.mpjpe, w.reconstructed.pa_mpjpe,
                  w.reconstructed.mpvpe, w.noisy.mpjpe, w.noisy.accel_error, w.rectified.mpjpe, w.rectified.accel_error,
                  w.rectified.mpjpe / w.noisy.mpjpe, w.rectified.accel_error / w.noisy.accel_error, w.smoothed.mpjpe,
                  w.smoothed.accel_error, w.worse, w.worst_ratio);
  }
  std::printf("(worse: clips whose rectified MPJPE is above their noisy input's; worst: the largest ratio of one clip)\n");
  std::printf("samples: %u, APD %.2f m (as many held-out windows: %.2f m), mean |accel| %.1f (held-out: %.1f)\n",
              uint32_t(r.samples.size()), r.apd_samples, r.apd_heldout, r.accel_samples, r.accel_heldout);
  std::printf("interpolation %s -> %s (%zu steps): mean |accel| %.1f (its clean ends: %.1f)\n", r.interpolation_from.c_str(),
              r.interpolation_to.c_str(), r.interpolation.size(), r.accel_interpolation, r.accel_ends);
  if (!a.report.empty()) {
    write_file_atomically(a.report, markdown(r, a));
    std::printf("wrote %s\n", a.report.c_str());
  }
  if (!a.pictures.empty()) {
    make_folder(a.pictures);
    std::vector<std::string> sample_labels, steps;
    for (size_t i = 0; i < r.samples.size(); ++i) sample_labels.push_back("sample " + std::to_string(i));
    const std::string end = " (held out, encoded and decoded)";
    for (size_t i = 0; i < r.interpolation.size(); ++i)
      steps.push_back(i == 0 ? r.interpolation_from + end
                             : i + 1 == r.interpolation.size() ? r.interpolation_to + end : "step " + std::to_string(i));
    MotionGridOptions g;
    write_motion_grid(join(a.pictures, "samples.png"), *model, r.samples, sample_labels, g);
    write_motion_grid(join(a.pictures, "interpolation.png"), *model, r.interpolation, steps, g);
    std::printf("wrote %s/samples.png and %s/interpolation.png\n", a.pictures.c_str(), a.pictures.c_str());
  }
  check_validation(*device);
  return 0;
}

}  // namespace

Command add_eval(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  app.add_option("pred", a->pred, "the estimate: a motion file (.npz / .bvh), or a folder of them");
  app.add_option("gt", a->gt, "the ground truth: a motion file, or a folder with files of the same names");
  app.add_option("--dataset", a->dataset,
                 "instead of PRED GT: measure the motion prior (--model, default the shipped one) on this `vmp dataset` "
                 "folder's held-out clips, per source: clean reconstruction, rectify of a noisy copy, samples, interpolation");
  app.add_option("--split", a->heldout.split, "with --dataset: which split")->capture_default_str();
  app.add_option("--model", a->common.model, "with --dataset: the model folder with the prior (default: the shipped prior)");
  app.add_option("--noise-rot", a->heldout.noise.rot, "with --dataset: noise std on every axis-angle component, radians")
      ->capture_default_str();
  app.add_option("--noise-trans", a->heldout.noise.trans, "with --dataset: noise std on the translation, metres")
      ->capture_default_str();
  app.add_option("--seed", a->heldout.noise.seed, "with --dataset: the noise's seed")->capture_default_str();
  app.add_flag("!--no-guard", a->heldout.window.guard.enabled,
               "with --dataset: rectify the noisy clips with the prior alone (the clean reconstruction always is)");
  app.add_option("--fit", a->heldout.window.fit.iterations,
                 "with --dataset: Gauss-Newton steps fitting each window's latent to the motion (reconstruction and rectify; "
                 "0: the encoder's mean, as the paper)")
      ->capture_default_str();
  app.add_option("--fit-jacobian-every", a->heldout.window.fit.jacobian_every,
                 "with --dataset --fit: the latent's Jacobian by forward differences every N steps, Broyden's updates "
                 "between")
      ->capture_default_str()
      ->check(CLI::Range(1u, 1000u));
  app.add_option("--samples", a->heldout.samples, "with --dataset: motions sampled for APD and the picture")
      ->capture_default_str()
      ->check(CLI::Range(2u, 256u));
  app.add_option("--report", a->report, "with --dataset: also write the table as Markdown to this file");
  app.add_option("--pictures", a->pictures, "with --dataset: write samples.png and interpolation.png into this folder");
  app.add_option("--capture", a->capture,
                 "instead of PRED GT: a capture's motion.json, measured against --labels (MPJPE, PA-MPJPE, 2-D pixels)");
  app.add_option("--labels", a->labels, "with --capture: the true joints of the video captured (`vmp render --labels`)");
  add_common_options(app, a->common, false);
  add_body_option(app, a->common.body);
  return [a] {
    if (!a->capture.empty() || !a->labels.empty()) return run_capture_accuracy(*a);
    return a->dataset.empty() ? run_pairs(*a) : run_heldout(*a);
  };
}

}  // namespace vmp::cli
