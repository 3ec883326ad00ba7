// SPDX-License-Identifier: MIT
// vmp synth MOTION... -o DIR: labelled synthetic views for the video encoder (vmp/capture/synthetic_views.h).
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <random>

#include "engine/error.h"
#include "vmp/capture/synthetic_views.h"
#include "vmp/cli/child_jobs.h"
#include "vmp/cli/commands.h"
#include "vmp/cli/common.h"
#include "vmp/io/npz.h"
#include "vmp/landmarks/pose_tracker.h"
#include "vmp/motion/clips.h"

namespace vmp::cli {

namespace {

struct SynthArgs {
  CommonOptions common;
  std::vector<std::string> inputs;
  std::string out;
  uint32_t views = 100, frames = 8, size = 64;
  uint64_t seed = 0;
  bool plain = false;
  std::string landmarks;  // a BlazePose model run on every view (empty: none)
  bool mirrored_crop = true;  // BlazePose also on each crop mirrored, as capture runs it
  uint32_t jobs = 1;      // child processes the views are split over
  std::string shard;      // "i/n": this process is job i of n and writes views v with v % n == i
};

std::string view_name(uint32_t v) {
  char name[32];
  std::snprintf(name, sizeof name, "view_%05u.npz", v);
  return name;
}

// "i/n" -> {i, n}; {0, 1} when empty.
std::pair<uint32_t, uint32_t> parse_shard(const std::string& s) {
  if (s.empty()) return {0, 1};
  unsigned i = 0, n = 0;
  char tail = 0;
  if (std::sscanf(s.c_str(), "%u/%u%c", &i, &n, &tail) != 2 || n == 0 || i >= n)
    VMP_FAIL("--shard '" + s + "': expected i/n with 0 <= i < n");
  return {i, n};
}

std::vector<double> as_double(const std::vector<float>& v) { return std::vector<double>(v.begin(), v.end()); }

// The tracker over a view's frames: "landmarks" [T, 33, 5] (x, y crop pixels, z, visibility, presence),
// "world" [T, 33, 3] metres and "found" [T] (0: no pose; its rows are zero).
std::map<std::string, NpzArray> blazepose_arrays(landmarks::PoseTracker& tracker, const SyntheticView& s) {
  const uint32_t L = landmarks::kBodyLandmarks;
  std::vector<double> points(size_t(s.frames) * L * 5, 0.0), world(size_t(s.frames) * L * 3, 0.0), found(s.frames, 0.0);
  tracker.reset();
  for (uint32_t t = 0; t < s.frames; ++t) {
    const landmarks::FramePose p = tracker.process(&s.images[size_t(t) * s.size * s.size * 3], s.size, s.size, t / 25.0);
    if (!p.found) continue;
    found[t] = 1;
    for (uint32_t j = 0; j < L; ++j) {
      const landmarks::Landmark& l = p.landmarks[j];
      const double row[5] = {l.x, l.y, l.z, l.visibility, l.presence};
      std::copy(row, row + 5, &points[(size_t(t) * L + j) * 5]);
      for (int k = 0; k < 3; ++k) world[(size_t(t) * L + j) * 3 + k] = p.world[j * 3 + k];
    }
  }
  const uint64_t T = s.frames;
  return {{"landmarks", {{T, L, 5}, points}}, {"world", {{T, L, 3}, world}}, {"found", {{T}, found}}};
}

int run_synth(SynthArgs& a) {
  check_output_folder(a.out);
  const auto [shard, shards] = parse_shard(a.shard);
  auto device = open_device(a.common);
  Model model(*device, ModelSources{});
  model.set_body(open_body(a.common));
  // Motions shorter than a view are left out (a dataset's short takes need not stop a long run), said once.
  std::vector<MotionClip> clips;
  std::vector<std::string> too_short;
  for (const std::string& p : a.inputs) {
    MotionClip m = resample(load_motion(p, *model.body()), 25);
    if (m.frames < a.frames)
      too_short.push_back(p);
    else
      clips.push_back(std::move(m));
  }
  if (clips.empty())
    VMP_FAIL("every motion is shorter than --frames " + std::to_string(a.frames) + " at 25 fps (e.g. '" + too_short[0] + "')");
  if (!too_short.empty() && shard == 0)
    std::fprintf(stderr, "synth: leaving out %zu of %zu motions shorter than %u frames at 25 fps (e.g. '%s')\n",
                 too_short.size(), a.inputs.size(), a.frames, too_short[0].c_str());
  make_folder(a.out);
  std::mt19937_64 rng(a.seed);
  ProgressLine progress(a.common.quiet);
  const BodyDressing dressing = dress_body(*model.body());
  // BlazePose on each view as capture runs it on a video (tracked and smoothed; a new track per view), so that
  // a lifter trained on these learns the detector's own errors.
  std::unique_ptr<landmarks::PoseTracker> tracker;
  if (!a.landmarks.empty()) {
    landmarks::PoseTrackerOptions o = blazepose_options(a.landmarks);
    o.average_mirrored_crop = a.mirrored_crop;
    tracker = std::make_unique<landmarks::PoseTracker>(*device, o);
  }
  const uint32_t mine = a.views > shard ? (a.views - shard + shards - 1) / shards : 0;  // v = shard, shard + shards, ...
  uint32_t written = 0;
  for (uint32_t v = 0; v < a.views; ++v) {
    const MotionClip& m = clips[rng() % clips.size()];
    const uint32_t first = uint32_t(rng() % (m.frames - a.frames + 1));
    MotionClip part;
    part.frames = a.frames, part.fps = 25, part.betas = m.betas;
    part.poses.assign(m.poses.begin() + size_t(first) * 72, m.poses.begin() + size_t(first + a.frames) * 72);
    part.trans.assign(m.trans.begin() + size_t(first) * 3, m.trans.begin() + size_t(first + a.frames) * 3);
    SyntheticViewOptions o;
    o.size = a.size;
    o.dressing = &dressing;
    SceneLook look;
    if (a.plain) {  // the look of the first synthetic views: a level camera turned about the body
      o.camera.yaw_deg = std::uniform_real_distribution<float>(0.f, 360.f)(rng);
      o.camera.view_height_m = std::uniform_real_distribution<float>(2.0f, 2.6f)(rng);
    } else {
      o.camera = random_camera(rng);
      part.betas = random_betas(rng);
      look = random_look(rng, int(a.size));
      o.look = &look;
    }
    if (v % shards != shard) continue;  // another job's view: drawn all the same, so that every job's are as one run's
    const SyntheticView s = render_view(model, part, o);
    const uint64_t T = a.frames, S = a.size;
    std::map<std::string, NpzArray> arrays = {{"images", NpzArray::uint8({T, S, S, 3}, s.images)},
                                  {"joints_2d", {{T, 24, 2}, as_double(s.joints_2d)}},
                                  {"cam", {{T, 3}, as_double(s.cam)}},
                                  {"poses", {{T, 72}, as_double(s.motion.poses)}},
                                  {"trans", {{T, 3}, as_double(s.motion.trans)}},
                                  {"betas", {{10}, as_double(s.motion.betas)}},
                                  {"mocap_framerate", {{}, {25.0}}},
                                  {"yaw_deg", {{}, {o.camera.yaw_deg}}},
                                  {"pitch_deg", {{}, {o.camera.pitch_deg}}},
                                  {"roll_deg", {{}, {o.camera.roll_deg}}},
                                  {"view_height_m", {{}, {o.camera.view_height_m}}},
                                  {"camera_distance_m", {{}, {o.camera.camera_distance_m}}},
                                  {"box_offset_m", {{2}, {o.camera.offset_x_m, o.camera.offset_y_m}}},
                                  {"background", NpzArray::string(a.plain ? "plain (default)" : look.background_kind)}};
    if (tracker) arrays.merge(blazepose_arrays(*tracker, s));
    write_npz(join(a.out, view_name(v)), arrays);
    progress.update("synth", ++written, mine, "views");
  }
  progress.done();
  check_validation(*device);
  std::printf("wrote %u views of %u frames (%ux%u crops) to %s\n", written, a.frames, a.size, a.size, a.out.c_str());
  return 0;
}

// --jobs N: the same command as N child processes (vmp/cli/child_jobs.h), job i writing the views v with
// v % N == i; progress from the view files written since the start (each is written whole, then renamed).
int run_synth_jobs(SynthArgs& a) {
  check_output_folder(a.out);
  if (a.views == 0) return run_synth(a);
  // The jobs make the folder once they have read the motions; a missing one is said here, once, not by each job.
  for (const std::string& p : a.inputs)
    if (!std::filesystem::is_regular_file(p)) VMP_FAIL(p + ": cannot open");
  const std::time_t start = std::time(nullptr);
  ProgressLine progress(a.common.quiet);
  ChildJobs how;
  how.extra_args = [](unsigned i, unsigned n) {
    return std::vector<std::string>{"--shard", std::to_string(i) + "/" + std::to_string(n), "-q"};
  };
  how.poll = [&] {
    uint32_t done = 0;
    for (uint32_t v = 0; v < a.views; ++v) {
      struct stat st {};
      if (::stat(join(a.out, view_name(v)).c_str(), &st) == 0 && st.st_mtime >= start) ++done;
    }
    progress.update("synth", done, a.views, "views");
  };
  const uint32_t jobs = std::min(a.jobs, a.views);
  run_child_jobs(jobs, how);
  progress.done();
  std::printf("wrote %u views of %u frames (%ux%u crops) to %s (%u jobs)\n", a.views, a.frames, a.size, a.size,
              a.out.c_str(), jobs);
  return 0;
}

}  // namespace

Command add_synth(CLI::App& app) {
  auto a = std::make_shared<SynthArgs>();
  app.add_option("inputs", a->inputs, "motions to draw (.npz / .bvh)")->required();
  app.add_option("-o,--out", a->out, "output folder: view_00000.npz, ... (images uint8 [T, S, S, 3] BGR, joints_2d, cam, "
                                     "poses and trans in the camera frame, betas)")->required();
  app.add_option("--views", a->views, "how many views")->capture_default_str();
  app.add_option("--frames", a->frames, "frames per view at 25 fps")->capture_default_str();
  app.add_option("--size", a->size, "crop side in pixels (the video encoder's image size)")->capture_default_str();
  app.add_option("--seed", a->seed, "random seed (motion, start, camera, body shape, look); a held-out set: another seed "
                                    "(cameras and shapes are drawn from continuous ranges, so none repeats)")->capture_default_str();
  app.add_flag("--plain", a->plain, "no domain randomisation: the motion's own body shape on a plain background, default "
                                    "colours and light, a level orthographic camera turned about the body (yaw) at a random "
                                    "zoom. Without it every view draws: body shape (betas ~ N(0, 1)), skin and clothing "
                                    "colours, light direction and ambient, a background (plain, gradient, noise, stripes, "
                                    "checker or blobs, sliding as the crop follows the person), camera yaw, pitch "
                                    "(-15..35 degrees), roll, zoom, lens (orthographic, or a pinhole 2.5-10 m away), box "
                                    "jitter, occluders and sensor noise");
  app.add_option("--landmarks", a->landmarks, "also run BlazePose (lite, full, heavy or a converted file) on every view, "
                                              "tracked and smoothed as capture runs it, and store what it found: "
                                              "landmarks [T, 33, 5], world [T, 33, 3], found [T]");
  app.add_flag_callback("--no-mirrored-crop", [a] { a->mirrored_crop = false; },
                        "with --landmarks: BlazePose once a frame, not also on the crop mirrored with the two averaged "
                        "(vmp capture --no-mirrored-crop)");
  app.add_option("--jobs", a->jobs, "split the views over this many processes, each with its own Vulkan device (on lavapipe "
                                    "one thread each unless LP_NUM_THREADS says otherwise): the same files as one process "
                                    "writes; 2 on a 2-core CPU renders about 1.9x the views a second")
      ->check(CLI::Range(1u, 64u))
      ->capture_default_str();
  app.add_option("--shard", a->shard, "(internal) i/n: write only the views v with v % n == i")->group("");
  add_common_options(app, a->common, false);
  add_body_option(app, a->common.body);
  return [a] { return a->jobs > 1 && a->shard.empty() ? run_synth_jobs(*a) : run_synth(*a); };
}

}  // namespace vmp::cli
