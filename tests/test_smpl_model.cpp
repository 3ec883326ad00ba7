// SPDX-License-Identifier: MIT
// The device SMPL layer against the PyTorch reference vmp/reference/smpl.py (written independently
// from the spec), on a body model file read by vmp::load_body_model; and the loader's errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/error.h"
#include "engine/safetensors.h"
#include "kernels/smpl.h"
#include "tests/kernel_check.h"
#include "tests/torch_golden.h"
#include "vmp/body/body_model.h"

namespace {

class SmplModelTest : public vmp_test::DeviceTest {};

TEST_F(SmplModelTest, DeviceSmplMatchesPyTorchWithin1e5Metres) {
  VMP_TORCH_GOLDEN(path, "smpl");
  const vmp::BodyModel body = vmp::load_body_model(path);  // the golden file is also a body model file
  engine::SafetensorsFile golden(path);
  const uint32_t F = std::stoi(golden.metadata().at("frames")), S = body.arrays.S;
  kernels::Gemm gemm(dev());
  kernels::SmplLayer layer(dev(), gemm, body.arrays, F);
  const auto betas = golden.read_f32("betas");
  std::vector<float> betas_padded(size_t(F) * kernels::round_up4(S), 0.f);
  for (uint32_t f = 0; f < F; ++f)
    for (uint32_t l = 0; l < S; ++l) betas_padded[f * kernels::round_up4(S) + l] = betas[f * S + l];
  vmp_test::DeviceTensor rot(golden.read_f32("rot6d")), b(betas_padded), t(golden.read_f32("trans"));
  engine::Stream s(dev());
  layer.record(s, F, kernels::RotationInput::rot6d, rot.binding(), b.binding(), t.binding());
  s.submit_and_wait();
  std::vector<float> verts(size_t(F) * body.arrays.V * 3), joints(size_t(F) * 72);
  dev().download(layer.vertices(), 0, verts.data(), verts.size() * 4);
  dev().download(layer.joints(), 0, joints.data(), joints.size() * 4);
  vmp_test::Tol tol;
  tol.abs = 1e-5;
  tol.rel = 0;
  EXPECT_TRUE(vmp_test::compare(verts, golden.read_f32("verts"), tol, "vertices vs PyTorch"));
  EXPECT_TRUE(vmp_test::compare(joints, golden.read_f32("joints"), tol, "joints vs PyTorch"));
  std::remove(path.c_str());
}

struct BodyFile {
  std::vector<engine::TensorToWrite> t;
  BodyFile() {
    const uint32_t V = 30;
    t.push_back({"v_template", {V, 3}, std::vector<float>(V * 3, 0.1f), {}});
    t.push_back({"shapedirs", {V, 3, 10}, std::vector<float>(V * 30, 0.f), {}});
    t.push_back({"posedirs", {V, 3, 207}, std::vector<float>(V * 3 * 207, 0.f), {}});
    t.push_back({"J_regressor", {24, V}, std::vector<float>(24 * V, 1.f / V), {}});
    t.push_back({"weights", {V, 24}, std::vector<float>(V * 24, 1.f / 24), {}});
    std::vector<int64_t> kt = {4294967295LL, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21};
    for (int i = 0; i < 24; ++i) kt.push_back(i);
    t.push_back({"kintree_table", {2, 24}, {}, kt});
  }
  engine::TensorToWrite& get(const std::string& n) {
    for (auto& x : t)
      if (x.name == n) return x;
    throw std::runtime_error(n);
  }
  std::string error() {
    const std::string path = testing::TempDir() + "/vmp_body.safetensors";
    engine::write_safetensors(path, t, {});
    std::string e;
    try {
      vmp::load_body_model(path);
    } catch (const engine::Error& x) {
      e = x.what();
    }
    std::remove(path.c_str());
    return e;
  }
};

TEST(BodyModelLoader, ClearErrorsNamingTheArray) {
  EXPECT_EQ(BodyFile().error(), "") << "the valid file loads";
  {
    BodyFile f;
    f.get("posedirs").shape = {30, 3, 206};
    f.get("posedirs").values.resize(30 * 3 * 206);
    EXPECT_NE(f.error().find("'posedirs' has shape [30, 3, 206], expected [30, 3, 207]"), std::string::npos) << f.error();
  }
  {
    BodyFile f;
    f.get("weights").values[5 * 24] = 0.5f;
    EXPECT_NE(f.error().find("weights row 5 sums to"), std::string::npos) << f.error();
  }
  {
    BodyFile f;
    f.get("shapedirs").values[7] = std::nanf("");
    EXPECT_NE(f.error().find("shapedirs holds NaN or Inf"), std::string::npos) << f.error();
  }
  {
    BodyFile f;
    f.get("kintree_table").ints[5] = 7;
    EXPECT_NE(f.error().find("parent of joint 5 is 7"), std::string::npos) << f.error();
  }
  {
    BodyFile f;
    f.t.erase(f.t.begin() + 3);  // J_regressor
    EXPECT_NE(f.error().find("'J_regressor' is missing"), std::string::npos) << f.error();
  }
}

}  // namespace
