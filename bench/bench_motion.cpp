// SPDX-License-Identifier: MIT
// The motion VAE's stages at the base config (d 256, 8 layers, ff 1024, 4 heads): the motion encoder
// and the generator in clips/s at T = 16 and T = 128 frames, batch 1, through the graph executor.
// Weights are random (the same for vmp and, with --torch, for nothing: the peer makes its own).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "bench/entries.h"
#include "bench/model_weights.h"
#include "engine/executor.h"
#include "kernels/ops.h"
#include "vmp/motion.h"

namespace bench {

void bench_motion(Session& session) {
  engine::Device& dev = session.device();
  vmp::MotionConfig cfg;
  if (session.tiny()) {
    cfg.d_model = 32;
    cfg.ff = 48;
    cfg.layers = 2;
    cfg.mapping_layers = 3;
  }
  const std::string tag = session.tiny() ? "tiny" : "base";
  std::vector<std::string> names;
  for (uint32_t T : {16u, 128u}) {
    names.push_back("motion encoder " + tag + " T=" + std::to_string(T));
    names.push_back("motion generator " + tag + " T=" + std::to_string(T));
  }
  bool any = false;
  for (const auto& n : names) any |= session.wants(n);
  if (!any) return;
  // Not verified against a reference here: test_motion_model checks these graphs against PyTorch.
  session.section("stages: motion VAE through the graph executor, batch 1, random weights (linear FLOPs; ratio to the arithmetic ceiling; correctness: test_motion_model)");
  engine::OpRegistry ops;
  kernels::register_ops(ops);
  for (uint32_t T : {16u, 128u}) {
    {
      const std::string name = "motion encoder " + tag + " T=" + std::to_string(T);
      if (session.wants(name)) {
        engine::Graph g;
        const auto x = g.input("x", {1, T, cfg.features});
        const auto kp = g.input("key_padding", {1, T + 2});
        const auto out = vmp::add_motion_encoder(g, x, kp, cfg);
        g.mark_output(out.mu);
        g.mark_output(out.logvar);
        engine::Executor ex(dev, g, ops, random_model_weight);
        ex.set_input("x", random_floats(size_t(T) * cfg.features, 3));
        ex.set_input("key_padding", std::vector<float>(T + 2, 0.f));
        Row r{name, "stages", {}, graph_flops(g), false};
        r.timing.wall_ms = time_calls(session.repeat(), [&] { ex.run(); });
        const bool finite = std::isfinite(ex.output("mu")[0]);
        if (!finite) r.ok = false, r.note = "non-finite output";
        const double cps = 1000.0 / r.timing.wall_ms.median;
        session.emit(std::move(r));
        std::printf("  %-48s   %.1f clips/s | activations %.2f MiB | weights %.1f MiB\n", "", cps,
                    ex.plan().peak / 1048576.0, ex.weight_bytes() / 1048576.0);
      }
    }
    {
      const std::string name = "motion generator " + tag + " T=" + std::to_string(T);
      if (session.wants(name)) {
        engine::Graph g;
        const auto z = g.input("z", {1, cfg.d_model});
        const auto kp = g.input("key_padding", {1, T});
        const auto out = vmp::add_motion_generator(g, z, kp, cfg);
        g.mark_output(out.raw);
        engine::Executor ex(dev, g, ops, random_model_weight);
        ex.set_input("z", random_floats(cfg.d_model, 4));
        ex.set_input("key_padding", std::vector<float>(T, 0.f));
        Row r{name, "stages", {}, graph_flops(g), false};
        r.timing.wall_ms = time_calls(session.repeat(), [&] { ex.run(); });
        const bool finite = std::isfinite(ex.output("raw_motion")[0]);
        if (!finite) r.ok = false, r.note = "non-finite output";
        const double cps = 1000.0 / r.timing.wall_ms.median;
        session.emit(std::move(r));
        std::printf("  %-48s   %.1f clips/s | activations %.2f MiB | weights %.1f MiB\n", "", cps,
                    ex.plan().peak / 1048576.0, ex.weight_bytes() / 1048576.0);
      }
    }
  }
}

}  // namespace bench
