// SPDX-License-Identifier: MIT
// The synthetic SMPL-format body: SMPL's sizes, a closed surface, regressed joints on the skeleton,
// a file that load_body_model reads back, and pictures of it (rest pose and a walking pose) that
// look like a person: written next to the test binary as synthetic_body_rest.png and _walk.png.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "engine/safetensors.h"
#include "kernels/gemm.h"
#include "kernels/smpl.h"
#include "tests/kernel_check.h"
#include "tests/torch_golden.h"
#include "vmp/body/synthetic_body.h"
#include "vmp/capture/render.h"
#include "vmp/io/npz.h"

namespace {

const vmp::SyntheticBody& body() {
  static const vmp::SyntheticBody b = vmp::make_synthetic_body();
  return b;
}

TEST(SyntheticBody, HasSmplsSizesAndIsAClosedSurface) {
  const auto& m = body().model;
  EXPECT_EQ(m.arrays.V, 6890u);
  EXPECT_EQ(m.faces.size(), 13776u * 3);
  EXPECT_EQ(m.arrays.S, 10u);
  std::map<std::pair<uint32_t, uint32_t>, int> edges;
  for (size_t t = 0; t < m.faces.size(); t += 3)
    for (int e = 0; e < 3; ++e) {
      uint32_t a = m.faces[t + e], b = m.faces[t + (e + 1) % 3];
      if (a > b) std::swap(a, b);
      ++edges[{a, b}];
    }
  for (const auto& kv : edges) ASSERT_EQ(kv.second, 2) << "edge " << kv.first.first << "-" << kv.first.second;
  EXPECT_EQ(int64_t(m.arrays.V) - int64_t(edges.size()) + int64_t(m.faces.size() / 3), 2) << "Euler characteristic";
  float lo = 1e9f, hi = -1e9f;
  for (uint32_t v = 0; v < m.arrays.V; ++v) {
    lo = std::min(lo, m.arrays.v_template[3 * v + 1]);
    hi = std::max(hi, m.arrays.v_template[3 * v + 1]);
  }
  EXPECT_NEAR(hi - lo, 1.72, 0.04) << "about 1.7 m tall";
}

TEST(SyntheticBody, RegressedRestJointsSitOnTheSkeleton) {
  const auto& a = body().model.arrays;
  for (int j = 0; j < 24; ++j)
    for (int k = 0; k < 3; ++k) {
      double x = 0;
      for (uint32_t v = 0; v < a.V; ++v) x += double(a.J_regressor[j * a.V + v]) * a.v_template[3 * v + k];
      EXPECT_NEAR(x, body().rest_joints[3 * j + k], 1e-5) << "joint " << j;
    }
  for (int i = 0; i < 14; ++i) {
    double s = 0;
    for (uint32_t v = 0; v < a.V; ++v) s += body().J_regressor_lsp14[i * a.V + v];
    EXPECT_NEAR(s, 1.0, 1e-5) << "LSP row " << i;
  }
}

TEST(SyntheticBody, FileRoundTripsThroughTheLoader) {
  const std::string path = testing::TempDir() + "/vmp_synthetic_body.safetensors";
  vmp::write_body_model(path, body());
  const vmp::BodyModel m = vmp::load_body_model(path);
  EXPECT_EQ(m.arrays.v_template, body().model.arrays.v_template);
  EXPECT_EQ(m.arrays.parents, body().model.arrays.parents);
  EXPECT_EQ(m.faces, body().model.faces);
  std::remove(path.c_str());
}

TEST(SyntheticBody, NpzBodyFilesLoadToo) {
  const auto& a = body().model.arrays;
  auto as_double = [](const std::vector<float>& v) { return std::vector<double>(v.begin(), v.end()); };
  std::vector<double> kt(48), faces(body().model.faces.begin(), body().model.faces.end());
  for (int j = 0; j < 24; ++j) kt[j] = a.parents[j] < 0 ? 4294967295.0 : a.parents[j], kt[24 + j] = j;
  const std::string path = testing::TempDir() + "/vmp_synthetic_body.npz";
  vmp::write_npz(path, {{"v_template", {{a.V, 3}, as_double(a.v_template)}},
                        {"shapedirs", {{a.V, 3, a.S}, as_double(a.shapedirs)}},
                        {"posedirs", {{a.V, 3, 207}, as_double(a.posedirs)}},
                        {"J_regressor", {{24, a.V}, as_double(a.J_regressor)}},
                        {"weights", {{a.V, 24}, as_double(a.weights)}},
                        {"kintree_table", {{2, 24}, kt}},
                        {"f", {{faces.size() / 3, 3}, faces}}});
  const vmp::BodyModel m = vmp::load_body_model(path);
  EXPECT_EQ(m.arrays.v_template, a.v_template);
  EXPECT_EQ(m.arrays.parents, a.parents);
  EXPECT_EQ(m.faces, body().model.faces);
  std::remove(path.c_str());
}

class SyntheticBodyRender : public vmp_test::DeviceTest {};

TEST_F(SyntheticBodyRender, DeviceSmplOnTheSyntheticBodyMatchesPyTorchWithin1e5Metres) {
  const std::string body_path = testing::TempDir() + "/vmp_synthetic_for_torch.safetensors";
  vmp::write_body_model(body_path, body());
  VMP_TORCH_GOLDEN(path, "smpl_on_body", body_path);
  engine::SafetensorsFile golden(path);
  const uint32_t F = std::stoi(golden.metadata().at("frames"));
  kernels::Gemm gemm(dev());
  kernels::SmplLayer layer(dev(), gemm, body().model.arrays, F);
  const auto betas = golden.read_f32("betas");
  std::vector<float> padded(size_t(F) * 12, 0.f);
  for (uint32_t f = 0; f < F; ++f)
    for (int l = 0; l < 10; ++l) padded[f * 12 + l] = betas[f * 10 + l];
  vmp_test::DeviceTensor rot(golden.read_f32("rot6d")), b(padded), t(golden.read_f32("trans"));
  engine::Stream s(dev());
  layer.record(s, F, kernels::RotationInput::rot6d, rot.binding(), b.binding(), t.binding());
  s.submit_and_wait();
  std::vector<float> verts(size_t(F) * 6890 * 3);
  dev().download(layer.vertices(), 0, verts.data(), verts.size() * 4);
  vmp_test::Tol tol;
  tol.abs = 1e-5;
  tol.rel = 0;
  EXPECT_TRUE(vmp_test::compare(verts, golden.read_f32("verts"), tol, "synthetic body vertices vs PyTorch"));
  std::remove(path.c_str());
  std::remove(body_path.c_str());
}

// Renders the posed body and checks the silhouette: a person-shaped bounding box, filled in.
void render_and_check(const std::vector<float>& aa, const std::string& file, double min_aspect) {
  engine::Device& dev = vmp_test::device();
  kernels::Gemm gemm(dev);
  kernels::SmplLayer layer(dev, gemm, body().model.arrays, 1);
  vmp_test::DeviceTensor rot(aa), betas(std::vector<float>(12, 0.f)), trans(std::vector<float>(3, 0.f));
  engine::Stream s(dev);
  layer.record(s, 1, kernels::RotationInput::axis_angle, rot.binding(), betas.binding(), trans.binding());
  s.submit_and_wait();
  std::vector<float> verts(6890 * 3);
  dev.download(layer.vertices(), 0, verts.data(), verts.size() * 4);
  vmp::RenderOptions o;
  const auto img = vmp::render_mesh(verts.data(), 6890, body().model.faces, o);
  vmp::write_png(file, img, o.width, o.height);
  int x0 = o.width, x1 = -1, y0 = o.height, y1 = -1, filled = 0;
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x) {
      const uint8_t* px = &img[(size_t(y) * o.width + x) * 3];
      if (px[0] == 245 && px[1] == 240 && px[2] == 235) continue;
      ++filled;
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
  ASSERT_GT(filled, 1000) << file;
  const double h = y1 - y0 + 1, w = x1 - x0 + 1;
  EXPECT_NEAR(h / o.height * o.view_height_m, 1.72, 0.15) << file << ": the body spans its height";
  EXPECT_GT(w / h, min_aspect) << file;
}

TEST_F(SyntheticBodyRender, RestPoseAndAWalkingPoseLookLikeAPerson) {
  std::vector<float> rest(72, 0.f);
  render_and_check(rest, "synthetic_body_rest.png", 0.8);  // T-pose: arms out, as wide as tall
  std::vector<float> walk(72, 0.f);
  auto set = [&](int joint, float x, float y, float z) {
    walk[3 * joint] = x, walk[3 * joint + 1] = y, walk[3 * joint + 2] = z;
  };
  set(1, -0.45f, 0, 0);   // left hip forward
  set(2, 0.35f, 0, 0);    // right hip back
  set(4, 0.35f, 0, 0);    // left knee
  set(5, 0.6f, 0, 0);     // right knee bent
  set(16, 0, 0, -1.2f);   // left shoulder: arm down
  set(17, 0, 0, 1.2f);    // right shoulder: arm down
  set(18, 0, -0.4f, 0);   // elbows bent
  set(19, 0, 0.4f, 0);
  render_and_check(walk, "synthetic_body_walk.png", 0.2);
}

}  // namespace
