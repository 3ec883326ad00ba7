// SPDX-License-Identifier: MIT
// The motion prior's commands: rectify, sample, interpolate; and convert (motion files to SMPL .npz).
#include <algorithm>
#include <cstdio>
#include <numeric>
#include <optional>

#include "engine/error.h"
#include "vmp/cli/commands.h"
#include "vmp/cli/common.h"
#include "vmp/model/prior_tools.h"
#include "vmp/motion/asf_motion.h"
#include "vmp/motion/gltf.h"
#include "vmp/motion/rigs.h"
#include "vmp/motion/smpl_bvh.h"

namespace vmp::cli {

namespace {

bool ends_with(const std::string& s, const char* e) {
  const std::string x(e);
  return s.size() >= x.size() && s.compare(s.size() - x.size(), x.size(), x) == 0;
}

void check_npz_output(const std::string& path) {
  if (!ends_with(path, ".npz")) VMP_FAIL("the output '" + path + "' must end in .npz");
}

void check_glb_output(const std::string& path) {
  if (!path.empty() && !ends_with(path, ".glb")) VMP_FAIL("the glTF output '" + path + "' must end in .glb");
}

// <stem>_000.npz, ... in dir; with a body, <stem>_000.glb, ... beside them.
void write_motions(const std::vector<MotionClip>& clips, const std::string& dir, const char* stem, const BodyModel* gltf_body) {
  make_folder(dir);
  for (size_t i = 0; i < clips.size(); ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "%s_%03zu", stem, i);
    save_motion_npz(join(dir, std::string(name) + ".npz"), clips[i]);
    if (gltf_body) write_gltf(join(dir, std::string(name) + ".glb"), clips[i], *gltf_body);
  }
  std::printf("wrote %zu motions of %u frames at %.0f fps: %s/%s_000.npz ... %s_%03zu.npz%s\n", clips.size(), clips[0].frames,
              clips[0].fps, dir.c_str(), stem, stem, clips.size() - 1, gltf_body ? " (and .glb beside each)" : "");
}

struct RectifyArgs {
  CommonOptions common;
  std::string input, out, gltf, rig;
  WindowOptions window;
};

int run_rectify(RectifyArgs& a) {
  check_npz_output(a.out);
  check_glb_output(a.gltf);
  auto device = open_device(a.common);
  auto model = open_model(*device, a.common, nullptr, DefaultModel::prior);
  require_prior(*model, a.common.model, true);
  if (a.window.fit.iterations && model->fit_directions().empty() && !a.common.quiet)
    std::fprintf(stderr, "vmp: the model has no fit_directions.safetensors: --fit moves each window's latent along every "
                         "one of its %u axes, several times slower (vmp/reference/fit_directions.py writes the file; "
                         "--fit 0 turns the fit off)\n",
                 model->motion_config().d_model);
  const std::optional<RigMap> rig = rig_option(a.rig);
  const MotionClip in = load_motion(a.input, *model->body(), rig ? &*rig : nullptr);
  RectifyResidual residual;
  const MotionClip out = rectify_motion(*model, in, a.window, &residual);
  save_motion_npz(a.out, out, {{"prior_residual_deg", residual.prior_residual_deg}, {"prior_fallback", residual.fallback}});
  if (!a.gltf.empty()) write_gltf(a.gltf, out, *model->body());
  check_validation(*device);
  std::printf("rectified %u frames at %.2f fps -> %s%s\n", out.frames, out.fps, a.out.c_str(),
              a.gltf.empty() ? "" : (" and " + a.gltf).c_str());
  const std::vector<float>& r = residual.prior_residual_deg;
  const size_t worst = size_t(std::max_element(r.begin(), r.end()) - r.begin());
  double share = 0;
  for (float f : residual.fallback) share += f / double(residual.fallback.size());
  std::printf("prior residual (turn from the prior's reconstruction to the input, rms over joints): mean %.1f deg, most "
              "%.1f deg at frame %zu; the guard took %.0f%% from the input (per frame in %s: prior_residual_deg, "
              "prior_fallback)\n",
              std::accumulate(r.begin(), r.end(), 0.0) / double(r.size()), r[worst], worst, 100 * share, a.out.c_str());
  return 0;
}

struct SampleArgs {
  CommonOptions common;
  uint32_t n = 4, frames = 0;
  uint64_t seed = 0;
  std::string out = "samples";
  bool gltf = false;
};

int run_sample(SampleArgs& a) {
  check_output_folder(a.out);
  auto device = open_device(a.common);
  auto model = open_model(*device, a.common, nullptr, DefaultModel::prior);
  require_prior(*model, a.common.model, false);
  const uint32_t frames = a.frames ? a.frames : model->motion_config().frames;
  const auto clips = sample_motions(*model, a.n, frames, a.seed);
  check_validation(*device);
  write_motions(clips, a.out, "sample", a.gltf ? model->body() : nullptr);
  return 0;
}

struct InterpolateArgs {
  CommonOptions common;
  std::string a, b, out = "interpolation";
  uint32_t steps = 5, frames = 0;
  bool gltf = false;
};

int run_interpolate(InterpolateArgs& a) {
  check_output_folder(a.out);
  auto device = open_device(a.common);
  auto model = open_model(*device, a.common, nullptr, DefaultModel::prior);
  require_prior(*model, a.common.model, true);
  const MotionClip ma = load_motion(a.a, *model->body()), mb = load_motion(a.b, *model->body());
  const uint32_t frames = a.frames ? a.frames : model->motion_config().frames;
  const auto clips = interpolate_motions(*model, ma, mb, a.steps, frames);
  check_validation(*device);
  write_motions(clips, a.out, "step", a.gltf ? model->body() : nullptr);
  return 0;
}

struct ConvertArgs {
  std::vector<std::string> inputs;
  std::string out, bvh, gltf, body, rig, asf;
  double amc_fps = 120;
  double fps = 0;
};

int run_convert(ConvertArgs& a) {
  check_npz_output(a.out);
  check_glb_output(a.gltf);
  CommonOptions c;
  c.body = a.body;
  const auto body = open_body(c);
  const std::optional<RigMap> rig = rig_option(a.rig);
  // An .amc with its .asf: both given (either order), or --asf, or the .asf beside it.
  std::string input, asf = a.asf;
  for (const std::string& f : a.inputs) {
    if (ends_with(f, ".asf")) {
      if (!asf.empty()) VMP_FAIL("two .asf skeletons given: " + asf + " and " + f);
      asf = f;
    } else {
      if (!input.empty()) VMP_FAIL("convert takes one motion (and, for an .amc, its .asf); given " + input + " and " + f);
      input = f;
    }
  }
  if (input.empty()) VMP_FAIL("no motion given: the .asf " + asf + " is a skeleton; add its .amc motion");
  if (!asf.empty() && !ends_with(input, ".amc")) VMP_FAIL("an .asf skeleton goes with an .amc motion, not " + input);
  MotionClip m = ends_with(input, ".amc")
                     ? motion_from_asf_amc(asf.empty() ? asf_beside(input) : asf, input, *body, a.amc_fps)
                     : load_motion(input, *body, rig ? &*rig : nullptr);
  if (a.fps > 0) m = resample(m, a.fps);
  save_motion_npz(a.out, m);
  std::printf("converted %u frames at %.2f fps -> %s\n", m.frames, m.fps, a.out.c_str());
  if (!a.bvh.empty()) {
    write_smpl_bvh(a.bvh, m, rest_joints_of(*body, m.betas), body->arrays.parents);
    std::printf("  and %s\n", a.bvh.c_str());
  }
  if (!a.gltf.empty()) {
    write_gltf(a.gltf, m, *body);
    std::printf("  and %s\n", a.gltf.c_str());
  }
  return 0;
}

constexpr const char* kGltfHelp =
    "also write it as glTF 2.0 (.glb): the body mesh skinned to the SMPL skeleton, the motion as its animation "
    "(three.js, Blender, game engines)";

void add_window_options(CLI::App& app, WindowOptions& w) {
  app.add_option("--window", w.window, "frames per window at the model's rate (default: the model config's frames)");
  app.add_option("--overlap", w.overlap, "frames shared by neighbouring windows (default: a quarter of the window)");
  app.add_option("--fit", w.fit.iterations,
                 "Gauss-Newton steps fitting each window's latent to the motion, from the encoder's mean (0: the "
                 "encoder's mean as it is, the paper's rectify; docs/MODEL.md)")
      ->capture_default_str();
  app.add_option("--fit-jacobian-every", w.fit.jacobian_every,
                 "with --fit: the latent's Jacobian by forward differences every N steps (one decode a latent "
                 "direction), Broyden's updates between (one decode a step)")
      ->capture_default_str()
      ->check(CLI::Range(1u, 1000u));
  app.add_flag("!--no-guard", w.guard.enabled,
               "the prior's reconstruction as it is: no falling back on the (denoised) input where the prior cannot "
               "reconstruct the motion (vmp/motion/rectify_guard.h)");
}

}  // namespace

Command add_rectify(CLI::App& app) {
  auto a = std::make_shared<RectifyArgs>();
  app.add_option("input", a->input, "the motion: AMASS-style .npz (SMPL poses) or a .bvh of a known rig (or --rig)")->required();
  app.add_option("-o,--out", a->out, "the rectified motion (.npz), same frame count and frame rate")->required();
  app.add_option("--gltf", a->gltf, kGltfHelp);
  add_rig_option(app, a->rig);
  add_window_options(app, a->window);
  add_common_options(app, a->common, true);
  return [a] { return run_rectify(*a); };
}

Command add_sample(CLI::App& app) {
  auto a = std::make_shared<SampleArgs>();
  app.add_option("-n,--n", a->n, "how many motions")->capture_default_str()->check(CLI::Range(1u, 4096u));
  app.add_option("--frames", a->frames, "frames per motion at 25 fps (default: the model config's frames)");
  app.add_option("--seed", a->seed, "random seed (the same seed gives the same motions)")->capture_default_str();
  app.add_option("-o,--out", a->out, "output folder: sample_000.npz, ...")->capture_default_str();
  app.add_flag("--gltf", a->gltf, "also write each motion as glTF 2.0 beside it (sample_000.glb, ...)");
  add_common_options(app, a->common, true);
  return [a] { return run_sample(*a); };
}

Command add_interpolate(CLI::App& app) {
  auto a = std::make_shared<InterpolateArgs>();
  app.add_option("a", a->a, "first motion (.npz or .bvh)")->required();
  app.add_option("b", a->b, "second motion (.npz or .bvh)")->required();
  app.add_option("--steps", a->steps, "motions along the path, both ends included")->capture_default_str()->check(CLI::Range(2u, 1000u));
  app.add_option("--frames", a->frames, "frames encoded from each end and decoded per step, at 25 fps (default: the config's)");
  app.add_option("-o,--out", a->out, "output folder: step_000.npz, ...")->capture_default_str();
  app.add_flag("--gltf", a->gltf, "also write each motion as glTF 2.0 beside it (step_000.glb, ...)");
  add_common_options(app, a->common, true);
  return [a] { return run_interpolate(*a); };
}

Command add_convert(CLI::App& app) {
  auto a = std::make_shared<ConvertArgs>();
  app.add_option("input", a->inputs,
                 "the motion: a .bvh of a known rig or one --rig maps, an .amc (with its .asf skeleton before or after "
                 "it, or --asf, or the .asf beside it), or an AMASS-style .npz; retargeted onto the body")
      ->required()
      ->expected(1, 2);
  app.add_option("--asf", a->asf, "the ASF skeleton of an .amc motion (default: SS.asf beside SS_TT.amc)");
  app.add_option("--amc-fps", a->amc_fps, "the frame rate of an .amc motion (the file does not say; CMU's is 120)")
      ->capture_default_str();
  app.add_option("-o,--out", a->out, "the SMPL motion (.npz)")->required();
  app.add_option("--bvh", a->bvh, "also write it as a BVH of the SMPL skeleton");
  app.add_option("--gltf", a->gltf, kGltfHelp);
  app.add_option("--fps", a->fps, "resample to this frame rate (default: keep the input's)");
  add_rig_option(app, a->rig);
  add_body_option(app, a->body);
  return [a] { return run_convert(*a); };
}

}  // namespace vmp::cli
