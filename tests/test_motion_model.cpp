// SPDX-License-Identifier: MIT
// The motion VAE's graphs against vmp/reference/model.py: fresh random weights and inputs per run
// (seeded; the seed is printed on failure), clips shorter than T, normalized error <= 1e-4.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "engine/error.h"
#include "engine/executor.h"
#include "engine/safetensors.h"
#include "kernels/ops.h"
#include "tests/kernel_check.h"
#include "tests/torch_golden.h"
#include "vmp/model/model.h"
#include "vmp/model/model_folder.h"
#include "vmp/model/motion_vae.h"
#include "vmp/model/video_encoder.h"

namespace {

class MotionModelTest : public vmp_test::DeviceTest {};

void check_encoder(engine::Device& dev, const std::string& config, unsigned seed) {
  VMP_TORCH_GOLDEN(path, "motion_encoder", config + " " + std::to_string(seed));
  engine::SafetensorsFile golden(path);
  const std::string meta = golden.metadata().at("config");
  const vmp::MotionConfig cfg = vmp::MotionConfig::from_json(meta);
  const auto x_info = golden.info("x");
  const uint32_t B = uint32_t(x_info.shape[0]), T = uint32_t(x_info.shape[1]);
  engine::Graph g;
  engine::TensorId x = g.input("x", {B, T, cfg.features});
  engine::TensorId kp = g.input("key_padding", {B, T + 2});
  const vmp::MotionEncoderOutputs out = vmp::add_motion_encoder(g, x, kp, cfg);
  g.mark_output(out.mu);
  g.mark_output(out.logvar);
  engine::Executor ex(dev, g, vmp_test::ops(), engine::safetensors_weights(golden));
  ex.set_input("x", golden.read_f32("x"));
  ex.set_input("key_padding", golden.read_f32("key_padding"));
  ex.run();
  const vmp_test::Tol tol = vmp_test::model_tolerance();
  const std::string tag = config + " seed " + std::to_string(seed) + " (" + meta + ")";
  EXPECT_TRUE(vmp_test::compare(ex.output("mu"), golden.read_f32("mu"), tol, "mu " + tag));
  EXPECT_TRUE(vmp_test::compare(ex.output("logvar"), golden.read_f32("logvar"), tol, "logvar " + tag));
  std::remove(path.c_str());
}

TEST_F(MotionModelTest, TinyMotionEncoderMatchesTheReference) {
  const unsigned seed = unsigned(std::chrono::steady_clock::now().time_since_epoch().count() % 100000);
  check_encoder(dev(), "tiny", seed);
}

TEST_F(MotionModelTest, BaseMotionEncoderMatchesTheReferenceOnOneClip) { check_encoder(dev(), "base", 7); }

void check_generator(engine::Device& dev, const std::string& config, unsigned seed) {
  VMP_TORCH_GOLDEN(path, "motion_generator", config + " " + std::to_string(seed));
  engine::SafetensorsFile golden(path);
  const std::string meta = golden.metadata().at("config");
  const vmp::MotionConfig cfg = vmp::MotionConfig::from_json(meta);
  const auto kp_info = golden.info("key_padding");
  const uint32_t B = uint32_t(kp_info.shape[0]), T = uint32_t(kp_info.shape[1]);
  engine::Graph g;
  engine::TensorId z = g.input("z", {B, cfg.d_model});
  engine::TensorId kp = g.input("key_padding", {B, T});
  const vmp::MotionGeneratorOutputs out = vmp::add_motion_generator(g, z, kp, cfg);
  g.mark_output(out.w);
  g.mark_output(out.raw);
  engine::Executor ex(dev, g, vmp_test::ops(), engine::safetensors_weights(golden));
  ex.set_input("z", golden.read_f32("z"));
  ex.set_input("key_padding", golden.read_f32("key_padding"));
  ex.run();
  const vmp_test::Tol tol = vmp_test::model_tolerance();
  const std::string tag = config + " seed " + std::to_string(seed) + " (" + meta + ")";
  EXPECT_TRUE(vmp_test::compare(ex.output(g.desc(out.w).name), golden.read_f32("w"), tol, "w " + tag));
  const auto raw = ex.output("raw_motion");
  EXPECT_TRUE(vmp_test::compare(raw, golden.read_f32("raw"), tol, "raw motion " + tag));
  const auto motion = vmp::finish_motion(raw, golden.read_f32("valid"), B, T, cfg.features);
  EXPECT_TRUE(vmp_test::compare(motion, golden.read_f32("motion"), tol, "motion " + tag));
  std::remove(path.c_str());
}

TEST_F(MotionModelTest, TinyGeneratorMatchesTheReference) {
  const unsigned seed = unsigned(std::chrono::steady_clock::now().time_since_epoch().count() % 100000);
  check_generator(dev(), "tiny", seed);
}

TEST_F(MotionModelTest, BaseGeneratorMatchesTheReferenceOnOneClip) { check_generator(dev(), "base", 8); }

// The shipped prior's own weights (trained, so with the value ranges the random ones lack), at its window.
TEST_F(MotionModelTest, ShippedPriorMatchesTheReference) {
  const std::string prior = vmp::shipped_prior_folder();
  ASSERT_FALSE(prior.empty()) << "vmp/data/prior is missing";
  check_encoder(dev(), prior, 3);
  check_generator(dev(), prior, 4);
}

TEST_F(MotionModelTest, SteBlockMatchesTheReference) {
  const unsigned seed = unsigned(std::chrono::steady_clock::now().time_since_epoch().count() % 100000);
  VMP_TORCH_GOLDEN(path, "ste_block", std::to_string(seed));
  engine::SafetensorsFile golden(path);
  const auto x_info = golden.info("x");
  const uint32_t F = uint32_t(x_info.shape[0]), N = uint32_t(x_info.shape[1]), C = uint32_t(x_info.shape[2]);
  vmp::SteBlockConfig cfg;
  cfg.frames = uint32_t(golden.info("key_padding").shape.at(1));
  cfg.heads = vmp::MotionConfig::from_json(golden.metadata().at("config")).heads;  // the same "heads" key
  const uint32_t B = F / cfg.frames;
  engine::Graph g;
  engine::TensorId x = g.input("x", {F, N, C});
  engine::TensorId kp = g.input("key_padding", {B, cfg.frames});
  engine::TensorId y = vmp::add_ste_block(g, x, "", cfg, &kp);
  g.mark_output(y);
  engine::Executor ex(dev(), g, vmp_test::ops(), engine::safetensors_weights(golden));
  ex.set_input("x", golden.read_f32("x"));
  ex.set_input("key_padding", golden.read_f32("key_padding"));
  ex.run();
  const vmp_test::Tol tol = vmp_test::model_tolerance();
  EXPECT_TRUE(vmp_test::compare(ex.output(g.desc(y).name), golden.read_f32("y"), tol,
                                "STE block seed " + std::to_string(seed)));
  std::remove(path.c_str());
}

void check_video_encoder(engine::Device& dev, const std::string& config, unsigned seed) {
  VMP_TORCH_GOLDEN(path, "video_encoder", std::to_string(seed) + " " + config);
  engine::SafetensorsFile golden(path);
  const auto meta = nlohmann::json::parse(golden.metadata().at("config"));
  vmp::VideoEncoderConfig cfg = vmp::VideoEncoderConfig::from_json(golden.metadata().at("config"));
  cfg.clips = meta.at("batch");
  cfg.frames = meta.at("frames");
  if (cfg.kind != "landmarks") {
    ASSERT_EQ(cfg.image, uint32_t(meta.at("image")));
  }
  const uint32_t F = cfg.clips * cfg.frames;
  engine::Graph g;
  engine::TensorId images = g.input(cfg.input_name(), cfg.input_shape(F));
  engine::TensorId valid = g.input("valid", {cfg.clips, cfg.frames});
  engine::TensorId kp = g.input("key_padding", {cfg.clips, cfg.frames});
  const vmp::VideoEncoderOutputs out = vmp::add_video_encoder(g, images, valid, kp, cfg);
  for (engine::TensorId t : {out.mu, out.logvar, out.cam, out.embedding, out.orient}) g.mark_output(t);
  engine::Executor ex(dev, g, vmp_test::ops(), engine::safetensors_weights(golden));
  ex.set_input(cfg.input_name(), golden.read_f32("images"));
  for (const char* name : {"valid", "key_padding"}) ex.set_input(name, golden.read_f32(name));
  ex.run();
  const vmp_test::Tol tol = vmp_test::model_tolerance();
  const std::string what = "video encoder " + config + " seed " + std::to_string(seed);
  EXPECT_TRUE(vmp_test::compare(ex.output("video.e"), golden.read_f32("e"), tol, what + " e"));
  EXPECT_TRUE(vmp_test::compare(ex.output("mu"), golden.read_f32("mu"), tol, what + " mu"));
  EXPECT_TRUE(vmp_test::compare(ex.output("logvar"), golden.read_f32("logvar"), tol, what + " logvar"));
  EXPECT_TRUE(vmp_test::compare(ex.output("cam"), golden.read_f32("cam"), tol, what + " cam"));
  EXPECT_TRUE(vmp_test::compare(ex.output("orient"), golden.read_f32("orient"), tol, what + " orient"));
  // The clip rotation applied as the reference's to_camera does (on the reference's orient, so that
  // only the turn itself is compared), the short clip's padded frames left zero.
  std::vector<float> motion = golden.read_f32("motion");
  const std::vector<float> frame_valid = golden.read_f32("valid");
  vmp::Clips clips{cfg.clips, cfg.frames, {}};
  for (uint32_t b = 0; b < cfg.clips; ++b) {
    uint32_t n = 0;
    for (uint32_t t = 0; t < cfg.frames; ++t) n += frame_valid[size_t(b) * cfg.frames + t] > 0.5f;
    clips.lengths.push_back(n);
  }
  vmp::to_camera(motion, golden.read_f32("orient"), clips);
  EXPECT_TRUE(vmp_test::compare(motion, golden.read_f32("motion_in_camera"), tol, what + " motion turned to the camera"));
  std::remove(path.c_str());
}

TEST_F(MotionModelTest, TinyVideoEncoderMatchesTheReference) {
  check_video_encoder(dev(), "tiny", unsigned(std::chrono::steady_clock::now().time_since_epoch().count() % 100000));
}

TEST_F(MotionModelTest, KeypointLiftingVideoEncoderMatchesTheReference) {
  check_video_encoder(dev(), "keypoints", unsigned(std::chrono::steady_clock::now().time_since_epoch().count() % 100000));
}

TEST_F(MotionModelTest, LandmarkLiftingVideoEncoderMatchesTheReference) {
  check_video_encoder(dev(), "landmarks", unsigned(std::chrono::steady_clock::now().time_since_epoch().count() % 100000));
}

TEST_F(MotionModelTest, BaseVideoEncoderMatchesTheReferenceOnOneClip) { check_video_encoder(dev(), "base", 11); }

// The shipped capture models (weights with the ranges training gives them, stored as float16) and the
// generator each was trained against: the landmark lifter (the default) and the HRNet image encoder
// (with its BatchNorm statistics).
TEST_F(MotionModelTest, TrainedCaptureModelMatchesTheReference) {
  const std::string folder = vmp::shipped_capture_folder();
  ASSERT_FALSE(folder.empty()) << "no shipped capture model (vmp/data/capture)";
  ASSERT_TRUE(std::ifstream(folder + "/video_encoder.safetensors").good()) << folder << " has no video encoder";
  check_video_encoder(dev(), folder, 5);
  check_generator(dev(), folder, 6);
}

TEST_F(MotionModelTest, TrainedHrnetCaptureModelMatchesTheReference) {
  const std::string folder = vmp::shipped_hrnet_capture_folder();
  ASSERT_FALSE(folder.empty()) << "no shipped HRNet capture model (vmp/data/capture_hrnet)";
  check_video_encoder(dev(), folder, 7);
  check_generator(dev(), folder, 8);
}

TEST_F(MotionModelTest, WeightsOfAnotherConfigAreAClearError) {
  VMP_TORCH_GOLDEN(path, "motion_encoder", "tiny 3");
  engine::SafetensorsFile golden(path);
  vmp::MotionConfig base;  // d_model 256, but the file holds the tiny model (32)
  engine::Graph g;
  engine::TensorId x = g.input("x", {3, 11, 157});
  engine::TensorId kp = g.input("key_padding", {3, 13});
  const auto out = vmp::add_motion_encoder(g, x, kp, base);
  g.mark_output(out.mu);
  g.mark_output(out.logvar);
  try {
    engine::Executor ex(dev(), g, vmp_test::ops(), engine::safetensors_weights(golden));
    ADD_FAILURE() << "a config/weights mismatch compiled";
  } catch (const engine::Error& e) {
    EXPECT_NE(std::string(e.what()).find("'skel_embedding.weight' has shape [32, 157], expected [256, 157]"),
              std::string::npos)
        << e.what();
  }
  std::remove(path.c_str());
}

}  // namespace
