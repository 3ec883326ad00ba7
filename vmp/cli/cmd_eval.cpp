// SPDX-License-Identifier: MIT
// vmp eval PRED GT: the metrics between two motion files, or between same-named files of two folders.
#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "engine/error.h"
#include "vmp/cli/commands.h"
#include "vmp/cli/common.h"
#include "vmp/model/prior_eval.h"
#include "vmp/motion/clips.h"

namespace vmp::cli {

namespace {

struct EvalArgs {
  CommonOptions common;
  std::string pred, gt;
};

void print_row(const std::string& name, const MotionErrors& e) {
  std::printf("%-28s %6u %9.2f %9.2f %9.2f %9.2f %9.2f %9.2f\n", name.c_str(), e.frames, e.mpjpe, e.pa_mpjpe, e.mpvpe,
              e.accel_error, e.accel_pred, e.accel_gt);
}

int run_eval(EvalArgs& a) {
  namespace fs = std::filesystem;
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
  MotionErrors sum;
  for (const auto& [p, g] : pairs) {
    const MotionErrors e = compare_motions(model, load_motion(p, *model.body()), load_motion(g, *model.body()));
    print_row(fs::path(g).filename().string(), e);
    for (auto [s, x] : {std::pair<double*, double>{&sum.mpjpe, e.mpjpe}, {&sum.pa_mpjpe, e.pa_mpjpe}, {&sum.mpvpe, e.mpvpe},
                        {&sum.accel_error, e.accel_error}, {&sum.accel_pred, e.accel_pred}, {&sum.accel_gt, e.accel_gt}})
      *s += x * e.frames;
    sum.frames += e.frames;
  }
  if (pairs.size() > 1) {
    for (double* s : {&sum.mpjpe, &sum.pa_mpjpe, &sum.mpvpe, &sum.accel_error, &sum.accel_pred, &sum.accel_gt}) *s /= sum.frames;
    print_row("all (frame-weighted)", sum);
  }
  std::printf("joints: SMPL's 24, pelvis-aligned; MPVPE on meshes posed without translation; accel in mm/frame^2\n");
  check_validation(*device);
  return 0;
}

}  // namespace

Command add_eval(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  app.add_option("pred", a->pred, "the estimate: a motion file (.npz / .bvh), or a folder of them")->required();
  app.add_option("gt", a->gt, "the ground truth: a motion file, or a folder with files of the same names")->required();
  add_common_options(app, a->common, false);
  add_body_option(app, a->common.body);
  return [a] { return run_eval(*a); };
}

}  // namespace vmp::cli
