// SPDX-License-Identifier: MIT
// The motion VAE's stages at the base config (d 256, 8 layers, ff 1024, 4 heads): the motion encoder
// and the generator in clips/s at T = 16 and T = 128 frames, batch 1, through the graph executor.
// Weights are random (the same for vmp and, with --torch, for nothing: the peer makes its own); each
// entry's builder is first verified on a PyTorch golden of the same config (bench/stage_goldens.h).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "bench/entries.h"
#include "bench/model_weights.h"
#include "bench/stage_goldens.h"
#include "engine/executor.h"
#include "kernels/ops.h"
#include "vmp/model/motion_vae.h"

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
  session.section("stages: motion VAE through the graph executor, batch 1, random weights (linear FLOPs; ratio to the arithmetic ceiling; verified: the same builders on a PyTorch golden)");
  const engine::OpRegistry& ops = kernels::all_ops();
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
        session.goldens().verify_motion_encoder(r);
        if (r.ok) r.timing.wall_ms = time_calls(session.repeat(), [&] { ex.run(); });
        if (r.ok && !std::isfinite(ex.output("mu")[0])) r.ok = false, r.note = "non-finite output";
        const bool ok = r.ok;
        const double cps = ok ? 1000.0 / r.timing.wall_ms.median : 0;
        session.emit(std::move(r));
        if (ok) std::printf("  %-48s   %.1f clips/s | activations %.2f MiB | weights %.1f MiB\n", "", cps,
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
        session.goldens().verify_motion_generator(r);
        if (r.ok) r.timing.wall_ms = time_calls(session.repeat(), [&] { ex.run(); });
        if (r.ok && !std::isfinite(ex.output("raw_motion")[0])) r.ok = false, r.note = "non-finite output";
        const bool ok = r.ok;
        const double cps = ok ? 1000.0 / r.timing.wall_ms.median : 0;
        session.emit(std::move(r));
        if (ok) std::printf("  %-48s   %.1f clips/s | activations %.2f MiB | weights %.1f MiB\n", "", cps,
                    ex.plan().peak / 1048576.0, ex.weight_bytes() / 1048576.0);
      }
    }
  }
}

}  // namespace bench
