// SPDX-License-Identifier: MIT
// The video encoder (HRNet backbone + spatial-temporal transformer + heads) on one clip of T frames,
// through the graph executor, in clips/s and frames/s. Random weights; correctness is
// test_motion_model's comparison with the PyTorch reference.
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
  vmp::VideoEncoderConfig cfg = session.tiny() ? vmp::VideoEncoderConfig::tiny() : vmp::VideoEncoderConfig::base();
  cfg.clips = 1;
  cfg.frames = session.tiny() ? 8 : 16;
  const std::string name = std::string("video encoder ") + (session.tiny() ? "tiny" : "base") + " T=" +
                           std::to_string(cfg.frames);
  if (!session.wants(name)) return;
  session.section("stages: video encoder through the graph executor, one clip (linear + conv FLOPs; correctness: test_motion_model)");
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
  r.timing.wall_ms = time_calls(session.repeat(), [&] { ex.run(); });
  const auto mu = ex.output("mu");
  for (float v : mu)
    if (!std::isfinite(v)) {
      r.ok = false;
      r.note = "non-finite output";
      break;
    }
  const double cps = 1000.0 / r.timing.wall_ms.median;
  session.emit(std::move(r));
  std::printf("  %-48s   %.2f clips/s = %.2f frames/s | %zu nodes | activations %.1f MiB\n", "", cps, cps * F,
              g.nodes().size(), ex.plan().peak / 1048576.0);
  if (session.profile()) std::printf("%s", ex.profile_table().c_str());
}

}  // namespace bench
