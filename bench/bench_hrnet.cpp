// SPDX-License-Identifier: MIT
// The whole HRNet-W32 backbone (docs/MODEL.md §6) through the graph executor, in frames/s.
// Verification: the same graph and weights at a small input size are evaluated by a CPU interpreter
// built from the kernels' references, and compared, before the real size is timed.
#include <chrono>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>

#include "bench/entries.h"
#include "bench/model_weights.h"
#include "engine/executor.h"
#include "kernels/conv2d.h"
#include "kernels/image.h"
#include "kernels/ops.h"
#include "vmp/model/hrnet.h"

namespace bench {
namespace {

// CPU evaluation of a graph made of conv2d and upsample_add nodes, from the kernels' references.
std::map<std::string, std::vector<float>> evaluate_cpu(const engine::Graph& g, const std::vector<float>& images) {
  std::map<std::string, std::vector<float>> v;
  auto padded = [&](uint32_t t, const std::vector<float>& dense) { return engine::pad_rows(g.desc(engine::TensorId{t}), dense); };
  v[g.tensors()[0].name] = padded(0, images);
  for (const engine::Node& n : g.nodes()) {
    const engine::TensorDesc& out = g.desc(n.outputs[0]);
    std::vector<float> y(out.rows() * out.row_stride(), 0.f);
    if (n.op == "conv2d") {
      const engine::TensorDesc& x = g.desc(n.inputs[0]);
      const kernels::Conv2dShape s = kernels::conv2d_node_shape(g, n);
      std::vector<float> w = random_model_weight(g.desc(n.inputs[1])), b;
      size_t next = 2;
      if (n.attrs.number("bias", 0) != 0) b = random_model_weight(g.desc(n.inputs[next++]));
      kernels::BatchNorm bn;
      bn.gamma = random_model_weight(g.desc(n.inputs[next]));
      bn.beta = random_model_weight(g.desc(n.inputs[next + 1]));
      bn.mean = random_model_weight(g.desc(n.inputs[next + 2]));
      bn.var = random_model_weight(g.desc(n.inputs[next + 3]));
      kernels::fold_batchnorm(w, b, bn, s.Cout);
      kernels::Epilogue e;
      if (n.attrs.string("act", "none") == "relu") e.act = kernels::Activation::relu;
      e.act_after_residual = n.attrs.number("act_after_residual", 0) != 0;
      const float* res = n.attrs.number("residual", 0) != 0 ? v.at(g.desc(n.inputs.back()).name).data() : nullptr;
      kernels::conv2d_ref(s, v.at(x.name).data(), w.data(), b.data(), res, y.data(), e);
    } else if (n.op == "upsample_add") {
      const engine::TensorDesc &a = g.desc(n.inputs[0]), &b = g.desc(n.inputs[1]);
      kernels::upsample_add_ref(v.at(a.name).data(), v.at(b.name).data(), y.data(), a.shape[0], a.shape[1], a.shape[2],
                                a.shape[3], a.shape[1] / b.shape[1],
                                n.attrs.string("act", "none") == "relu" ? kernels::Activation::relu : kernels::Activation::none);
    }
    v[out.name] = std::move(y);
  }
  return v;
}

struct Built {
  engine::Graph graph;
  vmp::HrnetFeatures features;
};

std::unique_ptr<Built> build(const vmp::HrnetConfig& cfg) {
  auto b = std::make_unique<Built>();
  engine::TensorId images = b->graph.input("images", {cfg.batch, cfg.height, cfg.width_px, 3});
  b->features = vmp::add_hrnet(b->graph, images, cfg);
  for (engine::TensorId t : {b->features.f8, b->features.f16, b->features.f32}) b->graph.mark_output(t);
  return b;
}

}  // namespace

void bench_hrnet(Session& session) {
  engine::Device& dev = session.device();
  vmp::HrnetConfig base;
  if (session.tiny()) {
    base.height = base.width_px = 64;
    base.width = 8;
    base.head = {8, 16, 32, 64};
  }
  const std::string tag = session.tiny() ? "HRNet-W8 64x64" : "HRNet-W32 224x224";
  const std::string n1 = tag + " batch 1", n4 = tag + " batch 4";
  if (!session.wants(n1) && !session.wants(n4)) return;
  session.section("stages: image backbone through the graph executor (ratio to the arithmetic ceiling)");
  const engine::OpRegistry& ops = kernels::all_ops();
  const engine::WeightSource weights = [](const engine::TensorDesc& d) { return random_model_weight(d); };

  // Verify the graph and weights at 32x32 (the CPU interpreter is too slow for 224x224).
  std::string verify_failure;
  {
    vmp::HrnetConfig small = base;
    small.batch = 1;
    small.height = small.width_px = 32;
    auto b = build(small);
    engine::Executor ex(dev, b->graph, ops, weights);
    const auto images = random_floats(size_t(32) * 32 * 3, 9);
    ex.set_input("images", images);
    ex.run();
    const auto cpu = evaluate_cpu(b->graph, images);
    Row probe{tag + " 32x32 check", "stages"};
    const engine::TensorDesc& f32 = b->graph.desc(b->features.f32);
    session.verify(probe, engine::pad_rows(f32, ex.output(f32.name)), cpu.at(f32.name), 5e-4f);
    if (!probe.ok) verify_failure = "32x32 check against the CPU interpreter: " + probe.note;
  }
  for (uint32_t batch : {1u, 4u}) {
    const std::string name = batch == 1 ? n1 : n4;
    if (!session.wants(name)) continue;
    vmp::HrnetConfig cfg = base;
    cfg.batch = batch;
    auto b = build(cfg);
    Row r{name, "stages", {}, cfg.flops(), false};
    if (!verify_failure.empty()) {
      r.ok = false;
      r.note = verify_failure;
      session.emit(std::move(r));
      continue;
    }
    r.verified = true;  // the same builder and weights agreed with the CPU interpreter at 32x32
    engine::ExecutorOptions eo;
    eo.profile = session.profile();
    engine::Executor ex(dev, b->graph, ops, weights, eo);
    ex.set_input("images", random_floats(size_t(batch) * cfg.height * cfg.width_px * 3, 10));
    r.timing.wall_ms = time_calls(session.repeat(), [&] { ex.run(); });
    const double fps = batch * 1000.0 / r.timing.wall_ms.median;
    r.items = batch, r.item_unit = "frames";
    const uint64_t peak = ex.plan().peak, total = ex.plan().total;
    const size_t nodes = b->graph.nodes().size();
    session.emit(std::move(r));
    std::printf("  %-48s   %.2f frames/s | %zu nodes | activations %.1f MiB planned (%.1f MiB unplanned)\n", "", fps,
                nodes, peak / 1048576.0, total / 1048576.0);
    if (session.profile()) std::printf("%s", ex.profile_table().c_str());
  }
}

}  // namespace bench
