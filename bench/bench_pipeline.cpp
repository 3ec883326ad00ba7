// SPDX-License-Identifier: MIT
// The whole capture path through vmp::Model on one generated clip: video encoder -> mu -> generator ->
// finished motion -> SMPL body (the synthetic stand-in, SMPL's sizes) -> joints and vertices back on
// the host. Random weights and random normalised frames: the timing does not depend on the values.
// Correctness: test_model_api (and the stage goldens in test_motion_model).
#include <cmath>
#include <cstdio>
#include <string>

#include "bench/entries.h"
#include "bench/model_weights.h"
#include "bench/stage_goldens.h"
#include "vmp/body/synthetic_body.h"
#include "vmp/model/model.h"

namespace bench {

void bench_pipeline(Session& session) {
  const bool tiny = session.tiny();
  vmp::ModelSources src;
  src.video = tiny ? vmp::VideoEncoderConfig::tiny() : vmp::VideoEncoderConfig::base();
  if (tiny) {  // vmp/reference/model.py TINY with 3 mapping layers, as bench_motion and the PyTorch peer
    src.motion.d_model = 32;
    src.motion.ff = 48;
    src.motion.layers = 2;
    src.motion.mapping_layers = 3;
  }
  const uint32_t T = tiny ? 8 : 16;
  const std::string name = std::string("capture ") + (tiny ? "tiny" : "base") + " T=" + std::to_string(T);
  if (!session.wants(name)) return;
  session.section("pipeline: vmp::Model::capture on one clip, frames -> motion -> SMPL vertices (FLOPs: linear + conv)");
  src.motion_generator = random_model_weight;
  src.video_encoder = random_model_weight;
  src.body = std::make_shared<vmp::BodyModel>(vmp::make_synthetic_body().model);
  vmp::Model model(session.device(), src);
  const uint32_t S = src.video.image;
  const std::vector<float> images = random_floats(size_t(T) * S * S * 3, 12);
  const vmp::Clips clips{1, T, {}};
  vmp::Capture out;
  Row r{name, "pipeline", {}, 0, false};
  // Its two graphs are the stages' builders: each verified on its PyTorch golden first.
  session.goldens().verify_video_encoder(r);
  session.goldens().verify_motion_generator(r);
  if (!r.ok) {
    session.emit(std::move(r));
    return;
  }
  r.timing.wall_ms = time_calls(session.repeat(), [&] { out = model.capture(images, clips); });
  {
    // FLOPs of the two graphs the capture runs, counted from the same builders.
    engine::Graph gv, gg;
    vmp::VideoEncoderConfig vc = src.video;
    vc.frames = T;
    vmp::add_video_encoder(gv, gv.input("images", {T, S, S, 3}), gv.input("valid", {1, T}), gv.input("kp", {1, T}), vc);
    vmp::add_motion_generator(gg, gg.input("z", {1, src.motion.d_model}), gg.input("kp", {1, T}), src.motion);
    r.work = graph_flops(gv) + graph_flops(gg);
  }
  for (float v : out.vertices)
    if (!std::isfinite(v)) {
      r.ok = false;
      r.note = "non-finite vertices";
      break;
    }
  if (out.vertices.size() != size_t(T) * src.body->arrays.V * 3) r.ok = false, r.note = "wrong vertex count";
  const double fps = T * 1000.0 / r.timing.wall_ms.median;
  r.items = T, r.item_unit = "frames";
  const double act = model.activation_bytes() / 1048576.0, weights = model.weight_bytes() / 1048576.0;
  session.emit(std::move(r));
  std::printf("  %-48s   %.2f frames/s | activations %.1f MiB, weights %.1f MiB (video encoder + generator)\n", "",
              fps, act, weights);
}

}  // namespace bench
