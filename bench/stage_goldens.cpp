// SPDX-License-Identifier: MIT
#include "bench/stage_goldens.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "bench/torch_peer.h"
#include "engine/executor.h"
#include "engine/safetensors.h"
#include "kernels/ops.h"
#include "vmp/model/motion_vae.h"
#include "vmp/model/video_encoder.h"

namespace bench {
namespace {

// The agreement tests' per-element bound (tests/torch_golden.h, model_tolerance).
constexpr float kTolerance = 1e-3f;

}  // namespace

StageGoldens::StageGoldens(Session& session, std::string script)
    : session_(session), script_(std::move(script)), config_(session.tiny() ? "tiny" : "base") {}

const StageGoldens::Check& StageGoldens::check(const std::string& stage, Run run) {
  auto it = checks_.find(stage);
  if (it != checks_.end()) return it->second;
  Check c;
  const std::string& python = torch_interpreter();
  if (python.empty()) {
    c.unverified_why = "no python3 that imports torch to make the PyTorch reference's golden";
    return checks_.emplace(stage, std::move(c)).first->second;
  }
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("vmp_bench_golden_" + stage + "_" + config_ + "_" + std::to_string(getpid()) + ".safetensors"))
                               .string();
  // The cases' arguments: motion stages "<config> <seed>", the video encoder "<seed> <config>".
  const std::string args = stage == "video_encoder" ? "5 " + config_ : config_ + " 5";
  const std::string cmd = python + " '" + script_ + "' " + stage + " '" + path + "' " + args + " >/dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    c.failure = "the PyTorch reference's golden could not be made: " + cmd;
  } else {
    try {
      c.outputs = run(session_.device(), path);
    } catch (...) {
      std::remove(path.c_str());
      throw;
    }
  }
  std::remove(path.c_str());
  return checks_.emplace(stage, std::move(c)).first->second;
}

void StageGoldens::judge(Row& row, const Check& c) const {
  if (!row.ok) return;
  if (!c.failure.empty()) {
    row.ok = false;
    row.note = c.failure;
    return;
  }
  if (!c.unverified_why.empty()) {
    row.verified = false;
    row.unverified_why = c.unverified_why;
    return;
  }
  for (const Output& o : c.outputs) {
    Row probe = row;  // Session::verify judges (and the --break hook corrupts) by the entry's name
    session_.verify(probe, o.got, o.want, kTolerance);
    row.verified = probe.verified;
    if (!probe.ok) {
      row.ok = false;
      row.note = o.what + " disagrees with the PyTorch reference: " + probe.note;
      return;
    }
  }
}

void StageGoldens::verify_motion_encoder(Row& row) {
  judge(row, check("motion_encoder", [](engine::Device& dev, const std::string& path) {
          const engine::SafetensorsFile g(path);
          const vmp::MotionConfig cfg = vmp::MotionConfig::from_json(g.metadata().at("config"));
          const auto x_shape = g.info("x").shape;
          const uint32_t B = uint32_t(x_shape[0]), T = uint32_t(x_shape[1]);
          engine::Graph graph;
          const auto out = vmp::add_motion_encoder(graph, graph.input("x", {B, T, cfg.features}),
                                                   graph.input("key_padding", {B, T + 2}), cfg);
          graph.mark_output(out.mu);
          graph.mark_output(out.logvar);
          engine::Executor ex(dev, graph, kernels::all_ops(), engine::safetensors_weights(g));
          ex.set_input("x", g.read_f32("x"));
          ex.set_input("key_padding", g.read_f32("key_padding"));
          ex.run();
          return std::vector<Output>{{"mu", ex.output("mu"), g.read_f32("mu")},
                                     {"logvar", ex.output("logvar"), g.read_f32("logvar")}};
        }));
}

void StageGoldens::verify_motion_generator(Row& row) {
  judge(row, check("motion_generator", [](engine::Device& dev, const std::string& path) {
          const engine::SafetensorsFile g(path);
          const vmp::MotionConfig cfg = vmp::MotionConfig::from_json(g.metadata().at("config"));
          const auto kp_shape = g.info("key_padding").shape;
          const uint32_t B = uint32_t(kp_shape[0]), T = uint32_t(kp_shape[1]);
          engine::Graph graph;
          const auto out =
              vmp::add_motion_generator(graph, graph.input("z", {B, cfg.d_model}), graph.input("key_padding", {B, T}), cfg);
          graph.mark_output(out.raw);
          engine::Executor ex(dev, graph, kernels::all_ops(), engine::safetensors_weights(g));
          ex.set_input("z", g.read_f32("z"));
          ex.set_input("key_padding", g.read_f32("key_padding"));
          ex.run();
          return std::vector<Output>{{"raw motion", ex.output(graph.desc(out.raw).name), g.read_f32("raw")}};
        }));
}

void StageGoldens::verify_video_encoder(Row& row) {
  judge(row, check("video_encoder", [](engine::Device& dev, const std::string& path) {
          const engine::SafetensorsFile g(path);
          const auto meta = nlohmann::json::parse(g.metadata().at("config"));
          vmp::VideoEncoderConfig cfg = vmp::VideoEncoderConfig::from_json(g.metadata().at("config"));
          cfg.clips = meta.at("batch");
          cfg.frames = meta.at("frames");
          const uint32_t F = cfg.clips * cfg.frames;
          engine::Graph graph;
          const auto out = vmp::add_video_encoder(graph, graph.input("images", {F, cfg.image, cfg.image, 3}),
                                                  graph.input("valid", {cfg.clips, cfg.frames}),
                                                  graph.input("key_padding", {cfg.clips, cfg.frames}), cfg);
          for (engine::TensorId t : {out.mu, out.logvar, out.cam}) graph.mark_output(t);
          engine::Executor ex(dev, graph, kernels::all_ops(), engine::safetensors_weights(g));
          for (const char* name : {"images", "valid", "key_padding"}) ex.set_input(name, g.read_f32(name));
          ex.run();
          return std::vector<Output>{{"mu", ex.output("mu"), g.read_f32("mu")},
                                     {"logvar", ex.output("logvar"), g.read_f32("logvar")},
                                     {"cam", ex.output("cam"), g.read_f32("cam")}};
        }));
}

}  // namespace bench
