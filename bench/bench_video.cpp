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
#include "bench/stage_goldens.h"
#include "vmp/model/model.h"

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
      session.section("stages: video encoder through the graph executor (linear + conv FLOPs; verified: the same builder on a PyTorch golden)");
    announced = true;
    // Through vmp::Model, as a program would run it: it splits a batch whose tensors would not fit in
    // one storage-buffer binding (4 base clips on lavapipe run as 2 x 2).
    vmp::ModelSources src;
    src.video = cfg;
    src.video_encoder = random_model_weight;
    vmp::Model model(session.device(), src);
    const uint32_t F = cfg.clips * cfg.frames;
    const std::vector<float> images = random_floats(size_t(F) * cfg.image * cfg.image * 3, 11);
    const vmp::Clips batch{cfg.clips, cfg.frames, {}};
    engine::Graph g;  // the same graph, for its FLOPs
    vmp::add_video_encoder(g, g.input("images", {F, cfg.image, cfg.image, 3}), g.input("valid", {cfg.clips, cfg.frames}),
                           g.input("key_padding", {cfg.clips, cfg.frames}), cfg);
    Row r{name, "stages", {}, graph_flops(g), false};
    session.goldens().verify_video_encoder(r);
    if (!r.ok) {
      session.emit(std::move(r));
      continue;
    }
    // Four base clips take half a minute a run: fewer runs, so that `all` stays within minutes.
    const int repeat = clips == 1 ? session.repeat() : std::max(2, session.repeat() / 2);
    vmp::VideoCode code;
    r.timing.wall_ms = time_calls(repeat, [&] { code = model.encode_video(images, batch); });
    for (float v : code.z.mu)
      if (!std::isfinite(v)) {
        r.ok = false;
        r.note = "non-finite output";
        break;
      }
    const double cps = cfg.clips * 1000.0 / r.timing.wall_ms.median;
    r.items = double(cfg.clips) * cfg.frames, r.item_unit = "frames";
    session.emit(std::move(r));
    std::printf("  %-48s   %.2f clips/s = %.2f frames/s | %zu nodes | activations %.1f MiB | weights %.1f MiB\n", "", cps,
                cps * cfg.frames, g.nodes().size(), model.activation_bytes() / 1048576.0, model.weight_bytes() / 1048576.0);
  }
}

}  // namespace bench
