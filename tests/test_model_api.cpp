// SPDX-License-Identifier: MIT
// vmp::Model, as a program would use it: weight files on disk in, host vectors out. The stages' graphs
// are checked against PyTorch in test_motion_model; here the goldens check that the API feeds them
// right (masks from lengths, frame padding to a multiple of 4, graph reuse), and capture is checked
// against its parts (decode of the video mu, then the double-precision SMPL reference).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>

#include "engine/error.h"
#include "engine/safetensors.h"
#include "kernels/smpl.h"
#include "tests/kernel_check.h"
#include "tests/torch_golden.h"
#include "vmp/body/synthetic_body.h"
#include "vmp/math/rotations.h"
#include "vmp/model/model.h"

namespace {

class ModelApiTest : public vmp_test::DeviceTest {};

std::vector<uint32_t> lengths_of(const std::vector<float>& valid, uint32_t B, uint32_t T) {
  std::vector<uint32_t> l(B, 0);
  for (uint32_t b = 0; b < B; ++b)
    for (uint32_t t = 0; t < T; ++t) l[b] += valid[size_t(b) * T + t] > 0.5f;
  return l;
}

TEST_F(ModelApiTest, EncodeVideoDecodeAndCaptureFromFiles) {
  const unsigned seed = unsigned(std::chrono::steady_clock::now().time_since_epoch().count() % 100000);
  VMP_TORCH_GOLDEN(video_path, "video_encoder", std::to_string(seed));
  VMP_TORCH_GOLDEN(gen_path, "motion_generator", "tiny " + std::to_string(seed));
  const std::string body_path = ::testing::TempDir() + "vmp_model_api_body.safetensors";
  const vmp::SyntheticBody synthetic = vmp::make_synthetic_body();
  vmp::write_body_model(body_path, synthetic);
  engine::SafetensorsFile video(video_path), gen(gen_path);
  vmp::Model model(dev(), {"", gen_path, video_path, body_path});
  const std::string tag = " seed " + std::to_string(seed);

  // encode_video: two clips of 4 frames, the second 2 long.
  const uint32_t B = uint32_t(video.info("valid").shape[0]), T = uint32_t(video.info("valid").shape[1]);
  const vmp::Clips clips{B, T, lengths_of(video.read_f32("valid"), B, T)};
  const auto images = video.read_f32("images");
  const vmp::VideoCode code = model.encode_video(images, clips);
  EXPECT_TRUE(vmp_test::compare(code.z.mu, video.read_f32("mu"), vmp_test::model_tolerance(), "mu" + tag));
  EXPECT_TRUE(vmp_test::compare(code.z.logvar, video.read_f32("logvar"), vmp_test::model_tolerance(), "logvar" + tag));
  EXPECT_TRUE(vmp_test::compare(code.cam, video.read_f32("cam"), vmp_test::model_tolerance(), "cam" + tag));
  EXPECT_TRUE(vmp_test::compare(code.orient, video.read_f32("orient"), vmp_test::model_tolerance(), "orient" + tag));

  // The short clip alone, 2 frames (padded to 4 inside): the same code as in the batch.
  const size_t frame = images.size() / (B * T);
  const uint32_t short_len = clips.lengths[1];
  const std::vector<float> short_clip(images.begin() + T * frame, images.begin() + (T + short_len) * frame);
  const vmp::VideoCode alone = model.encode_video(short_clip, {1, short_len, {}});
  const auto mu_all = video.read_f32("mu");
  const size_t d = mu_all.size() / B;
  EXPECT_TRUE(vmp_test::compare(alone.z.mu, std::vector<float>(mu_all.begin() + d, mu_all.end()), vmp_test::model_tolerance(),
                                "mu of the short clip alone" + tag));
  EXPECT_EQ(alone.cam.size(), size_t(short_len) * 3);

  // decode: the generator golden's clips of lengths 9, 6, 1.
  const uint32_t GB = uint32_t(gen.info("z").shape[0]), GT = uint32_t(gen.info("valid").shape[1]);
  const vmp::Clips gclips{GB, GT, lengths_of(gen.read_f32("valid"), GB, GT)};
  EXPECT_TRUE(vmp_test::compare(model.decode(gen.read_f32("z"), gclips), gen.read_f32("motion"), vmp_test::model_tolerance(), "motion" + tag));

  // capture = decode(encode_video(images).mu) turned to the camera, then the body posed by every
  // frame's motion.
  const vmp::Capture cap = model.capture(images, clips);
  auto motion = model.decode(code.z.mu, clips);
  vmp::to_camera(motion, code.orient, clips);
  EXPECT_EQ(cap.motion, motion);
  EXPECT_EQ(cap.cam, code.cam);
  EXPECT_EQ(cap.orient, code.orient);
  const kernels::SmplArrays& body = synthetic.model.arrays;
  ASSERT_EQ(cap.joints.size(), size_t(B) * T * 24 * 3);
  ASSERT_EQ(cap.vertices.size(), size_t(B) * T * body.V * 3);
  std::vector<float> want_v, want_j;
  for (uint32_t f = 0; f < B * T; ++f) {
    const float* p = &motion[size_t(f) * 157];
    std::vector<float> R(24 * 9), betas(body.S, 0.f), v(size_t(body.V) * 3), j(72);
    for (int k = 0; k < 24; ++k) vmp::rot::rot6d_to_matrix(p + 3 + 6 * k, &R[size_t(k) * 9]);
    std::copy_n(p + 147, 10, betas.begin());
    kernels::smpl_ref(body, 1, R.data(), betas.data(), p, v.data(), j.data());
    want_v.insert(want_v.end(), v.begin(), v.end());
    want_j.insert(want_j.end(), j.begin(), j.end());
  }
  vmp_test::Tol body_tol;
  body_tol.abs = body_tol.rel = 1e-4;
  EXPECT_TRUE(vmp_test::compare(cap.joints, want_j, body_tol, "capture joints" + tag));
  EXPECT_TRUE(vmp_test::compare(cap.vertices, want_v, body_tol, "capture vertices" + tag));
  std::remove(video_path.c_str());
  std::remove(gen_path.c_str());
  std::remove(body_path.c_str());
}

TEST_F(ModelApiTest, MissingWeightsAndBadSizesAreClearErrors) {
  VMP_TORCH_GOLDEN(gen_path, "motion_generator", "tiny 5");
  vmp::Model model(dev(), {"", gen_path, "", ""});
  const auto message = vmp_test::error_of;
  EXPECT_NE(message([&] { model.encode_motion(std::vector<float>(157 * 4), {1, 4, {}}); }).find("motion_encoder: no weights"),
            std::string::npos);
  EXPECT_NE(message([&] { model.encode_video({}, {1, 4, {}}); }).find("video_encoder: no weights"), std::string::npos);
  EXPECT_NE(message([&] { model.decode(std::vector<float>(31), {1, 4, {}}); }).find("z must hold clips x 32 floats"),
            std::string::npos);
  EXPECT_NE(message([&] { model.decode(std::vector<float>(64), {2, 4, {4, 5}}); }).find("clip 1 has length 5"),
            std::string::npos);
  std::vector<float> j, v;
  EXPECT_NE(message([&] { model.pose(std::vector<float>(157), 1, j, v); }).find("no body model"), std::string::npos);
  std::remove(gen_path.c_str());
}

TEST(FitDirections, LoadedAndCheckedForShapeAndOrthonormalRows) {
  const std::string path = testing::TempDir() + "/vmp_fit_directions.safetensors";
  const auto write = [&](const std::vector<uint64_t>& shape, const std::vector<float>& values) {
    engine::write_safetensors(path, {{"directions", shape, values, {}, {}}}, {});
  };
  // Two orthonormal rows of a 3-D latent: a rotation's first rows.
  const float c = std::cos(0.3f), s = std::sin(0.3f);
  write({2, 3}, {c, -s, 0, s, c, 0});
  const std::vector<float> d = vmp::load_fit_directions(path, 3);
  ASSERT_EQ(d.size(), 6u);
  EXPECT_FLOAT_EQ(d[1], -s);
  const auto message = [&](uint32_t latent) { return vmp_test::error_of([&] { vmp::load_fit_directions(path, latent); }); };
  EXPECT_NE(message(4).find("must be [k, 4]"), std::string::npos) << message(4);
  write({2, 3}, {1, 0, 0, 0.1f, 1, 0});
  EXPECT_NE(message(3).find("not orthonormal (rows 0 and 1"), std::string::npos) << message(3);
  write({1, 3}, {2, 0, 0});
  EXPECT_NE(message(3).find("not orthonormal (rows 0 and 0"), std::string::npos) << message(3);
  write({3}, {1, 0, 0});
  EXPECT_NE(message(3).find("must be [k, 3]"), std::string::npos) << message(3);
  std::remove(path.c_str());
  EXPECT_NE(message(3).find(path), std::string::npos) << message(3);
}

TEST(ModelConfig, BadConfigsAreClearErrors) {
  using vmp::MotionConfig;
  using vmp::VideoEncoderConfig;
  EXPECT_NE(vmp_test::error_of([] { MotionConfig::from_json("{not json"); }).find("model config is not valid JSON"), std::string::npos);
  EXPECT_NE(vmp_test::error_of([] { MotionConfig::from_json("[1]"); }).find("must be a JSON object"), std::string::npos);
  EXPECT_NE(vmp_test::error_of([] { MotionConfig::from_json(R"({"heads": -4})"); }).find("'heads' must be a non-negative integer"),
            std::string::npos);
  EXPECT_NE(vmp_test::error_of([] { MotionConfig::from_json(R"({"heads": 0})"); }).find("split into heads"), std::string::npos);
  EXPECT_NE(vmp_test::error_of([] { VideoEncoderConfig::from_json(R"({"head": [8, 16]})"); }).find("head must list 4 widths"),
            std::string::npos);
  EXPECT_NE(vmp_test::error_of([] { VideoEncoderConfig::from_json(R"({"image": 100})"); }).find("multiple of 32"), std::string::npos);
  const VideoEncoderConfig tiny = VideoEncoderConfig::from_json(
      R"({"width": 8, "head": [8, 16, 32, 64], "d_model": 32, "heads": 4, "blocks": 2, "max_frames": 8, "image": 64})");
  EXPECT_EQ(tiny.head[3], 64u);
  EXPECT_EQ(tiny.d_model, 32u);
  EXPECT_EQ(tiny.image, 64u);
}

}  // namespace
