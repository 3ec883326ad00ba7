// SPDX-License-Identifier: MIT
// The video encoder (HRNet backbone + spatial-temporal transformer + heads) on 1 and 4 clips of T frames,
// through the graph executor, in clips/s and frames/s. Random weights; correctness is
// test_motion_model's comparison with the PyTorch reference.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "bench/entries.h"
#include "bench/model_weights.h"
#include "engine/executor.h"
#include "kernels/ops.h"
#include "vmp/video.h"

namespace bench {

void bench_video(Session& session) {
  vmp::VideoEncoderConfig base = session.tiny() ? vmp::VideoEncoderConfig::tiny() : vmp::VideoEncoderConfig::base();
  base.frames = session.tiny() ? 8 : 16;
  const std::string tag = std::string("video encoder ") + (session.tiny() ? "tiny" : "base");
  bool announced = false;
  for (uint32_t clips : {1u, 4u}) {
    vmp::VideoEncoderConfig cfg = base;
    cfg.clips = clips;
    const std::string name = tag + (clips == 1 ? "" : " 4 clips") + " T=" + std::to_string(cfg.frames);
    if (!session.wants(name)) continue;
    if (!announced)
      session.section("stages: video encoder through the graph executor (linear + conv FLOPs; correctness: test_motion_model)");
    announced = true;
    engine::OpRegistry ops;
    kernels::register_ops(ops);
    engine::Graph g;
    const uint32_t F = cfg.clips * cfg.frames;
    const auto images = g.input("images", {F, cfg.image, cfg.image, 3});
    const auto valid = g.input("valid", {cfg.clips, cfg.frames});
    const auto kp = g.input("key_padding", {cfg.clips, cfg.frames});
    const auto out = vmp::add_video_encoder(g, images, valid, kp, cfg);
    for (engine::TensorId t : {out.mu, out.logvar, out.cam}) g.mark_output(t);
    engine::ExecutorOptions eo;
    eo.profile = session.profile();
    engine::Executor ex(session.device(), g, ops, random_model_weight, eo);
    ex.set_input("images", random_floats(size_t(F) * cfg.image * cfg.image * 3, 11));
    ex.set_input("valid", std::vector<float>(F, 1.f));
    ex.set_input("key_padding", std::vector<float>(F, 0.f));
    Row r{name, "stages", {}, graph_flops(g), false};
    // Four base clips take half a minute a run: fewer runs, so that `all` stays within minutes.
    const int repeat = clips == 1 ? session.repeat() : std::max(2, session.repeat() / 2);
    r.timing.wall_ms = time_calls(repeat, [&] { ex.run(); });
    for (float v : ex.output("mu"))
      if (!std::isfinite(v)) {
        r.ok = false;
        r.note = "non-finite output";
        break;
      }
    const double cps = cfg.clips * 1000.0 / r.timing.wall_ms.median;
    session.emit(std::move(r));
    std::printf("  %-48s   %.2f clips/s = %.2f frames/s | %zu nodes | activations %.1f MiB | weights %.1f MiB\n", "", cps,
                cps * cfg.frames, g.nodes().size(), ex.plan().peak / 1048576.0, ex.weight_bytes() / 1048576.0);
    if (session.profile()) std::printf("%s", ex.profile_table().c_str());
  }
}

}  // namespace bench
