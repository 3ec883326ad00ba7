// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "kernels/gemm.h"
#include "kernels/rotation.h"
#include "kernels/smpl.h"
#include "tests/kernel_check.h"
#include "vmp/math/rotations.h"

namespace {

using vmp_test::Tensors;
const int32_t kParents[24] = {-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21};

double det3(const float* R) {
  return double(R[0]) * (double(R[4]) * R[8] - double(R[5]) * R[7]) - double(R[1]) * (double(R[3]) * R[8] - double(R[5]) * R[6]) +
         double(R[2]) * (double(R[3]) * R[7] - double(R[4]) * R[6]);
}

// The kernel's CPU reference (kernels::) and the host's conversions (vmp::rot::) are separate code
// (vmp/math/rotations.h says why); both must give these answers.
using RotationFn = void (*)(const float*, float*);
struct Conversions {
  const char* name;
  RotationFn rot6d, axis_angle;
};
const Conversions kBoth[] = {{"kernel reference", kernels::rot6d_to_matrix, kernels::axis_angle_to_matrix},
                             {"host", vmp::rot::rot6d_to_matrix, vmp::rot::axis_angle_to_matrix}};

TEST(Rotation, KnownAnswersAndConventionMixups) {
  for (const Conversions& c : kBoth) {
    SCOPED_TRACE(c.name);
    const float a6[6] = {0, -1, 0, 1, 0, 0};  // Rz(90 deg) in the ACTOR (rows) convention
    float R[9];
    c.rot6d(a6, R);
    const float want[9] = {0, -1, 0, 1, 0, 0, 0, 0, 1};
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(R[i], want[i], 1e-7) << i;
    const float b6[6] = {0, -1, 1, 0, 0, 0};  // the same rotation in the SPIN/VIBE (columns) convention
    c.rot6d(b6, R);
    EXPECT_NEAR(det3(R), 0.0, 1e-6) << "a column-convention 6D must give a degenerate basis";
    const float aa[3] = {0, 0, float(M_PI / 2)};
    c.axis_angle(aa, R);
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(R[i], want[i], 1e-6) << i;
    const float zero[6] = {0, 0, 0, 0, 0, 0};  // no NaN from a zero vector, in either
    c.axis_angle(zero, R);
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(R[i], i % 4 == 0 ? 1.f : 0.f, 1e-7) << i;
    c.rot6d(zero, R);
    for (float x : R) EXPECT_TRUE(std::isfinite(x));
  }
}

TEST(Rotation, HostAgreesWithKernelReference) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-3, 3);
  for (int t = 0; t < 1000; ++t) {
    float in[6], a[9], b[9];
    for (float& x : in) x = u(rng);
    kernels::rot6d_to_matrix(in, a);
    vmp::rot::rot6d_to_matrix(in, b);
    for (int i = 0; i < 9; ++i) ASSERT_NEAR(a[i], b[i], 1e-6) << "6D, trial " << t;
    kernels::axis_angle_to_matrix(in, a);
    vmp::rot::axis_angle_to_matrix(in, b);
    for (int i = 0; i < 9; ++i) ASSERT_NEAR(a[i], b[i], 1e-6) << "axis-angle, trial " << t;
  }
}

TEST(Rotation, RoundTrips) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1, 1);
  for (int t = 0; t < 500; ++t) {
    float aa[3] = {u(rng), u(rng), u(rng)}, R[9], d6[6], R2[9], back[3];
    const float scale = 3.0f * (t % 100) / 100.f;  // angles from 0 to ~3 rad (and exactly 0)
    for (float& x : aa) x *= scale;
    vmp::rot::axis_angle_to_matrix(aa, R);
    EXPECT_NEAR(det3(R), 1.0, 1e-5);
    vmp::rot::matrix_to_rot6d(R, d6);
    vmp::rot::rot6d_to_matrix(d6, R2);
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(R2[i], R[i], 2e-6);
    vmp::rot::matrix_to_axis_angle(R, back);
    float R3[9];
    vmp::rot::axis_angle_to_matrix(back, R3);
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(R3[i], R[i], 2e-5) << "trial " << t;
  }
  // Near pi the axis comes from the symmetric part: both sides of pi, about each axis.
  for (int axis = 0; axis < 3; ++axis)
    for (float delta : {1e-5f, 1e-3f, 0.f}) {
      float pi_aa[3] = {0.f, 0.f, 0.f};
      pi_aa[axis] = float(M_PI) - delta;
      float R[9], back[3], R2[9];
      vmp::rot::axis_angle_to_matrix(pi_aa, R);
      vmp::rot::matrix_to_axis_angle(R, back);
      vmp::rot::axis_angle_to_matrix(back, R2);
      for (int i = 0; i < 9; ++i) EXPECT_NEAR(R2[i], R[i], 1e-4) << "axis " << axis << " delta " << delta;
    }
}

class RotationDeviceTest : public vmp_test::DeviceTest {};

TEST_F(RotationDeviceTest, DeviceMatchesReferenceIncludingDegenerateInputs) {
  kernels::RotationToMatrix op(dev());
  for (auto kind : {kernels::RotationInput::rot6d, kernels::RotationInput::axis_angle})
    for (uint32_t n : {1u, 7u, 1000u}) {
      const uint32_t w = kind == kernels::RotationInput::rot6d ? 6 : 3;
      auto x = vmp_test::random_uniform(size_t(n) * w, n + w, -2.f, 2.f);
      if (n >= 7) {
        std::fill(x.begin(), x.begin() + w, 0.f);  // all zero
        if (w == 6)
          for (int i = 0; i < 3; ++i) x[6 + 3 + i] = 2 * x[6 + i];  // parallel rows
      }
      vmp_test::OpCase c{std::string(w == 6 ? "6D" : "axis-angle") + " n=" + std::to_string(n), {x}, {size_t(n) * 9}, {}};
      c.tol.abs = c.tol.rel = 2e-6;
      auto r = vmp_test::matches_reference(
          c, [&](engine::Stream& s, const auto& in, const auto& out) { op.record(s, kind, in[0], out[0], n); },
          [&](const Tensors& in, Tensors& out) {
            for (uint32_t i = 0; i < n; ++i)
              (w == 6 ? kernels::rot6d_to_matrix : kernels::axis_angle_to_matrix)(&in[0][i * w], &out[0][i * 9]);
            // Parallel 6D rows leave b2 as rounding noise, whose direction differs between float and
            // double: that row only has to stay finite, checked below.
            if (w == 6 && n >= 7)
              for (int e = 0; e < 9; ++e) out[0][9 + e] = std::numeric_limits<float>::quiet_NaN();
          });
      if (w == 6 && n >= 7) {
        EXPECT_FALSE(r) << "(the poisoned row must mismatch)";
        vmp_test::DeviceTensor in(x);
        vmp_test::GuardedOutput out(size_t(n) * 9);
        engine::Stream st(dev());
        op.record(st, kind, in.binding(), out.binding(), n);
        st.submit_and_wait();
        auto got = out.download();
        for (size_t i = 0; i < got.size(); ++i) EXPECT_TRUE(std::isfinite(got[i])) << "degenerate 6D gave a non-finite value at " << i;
        std::vector<float> want(got.size());
        for (uint32_t i = 0; i < n; ++i) kernels::rot6d_to_matrix(&x[i * 6], &want[i * 9]);
        for (int e = 0; e < 9; ++e) got[9 + e] = want[9 + e];
        EXPECT_TRUE(vmp_test::compare(got, want, c.tol, c.name + " (other rows)"));
      } else {
        EXPECT_TRUE(r);
      }
    }
}

// A random body with SMPL's shapes and structure (rows of the regressor and weights sum to 1).
kernels::SmplArrays random_body(uint32_t V, uint32_t S, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1), pos(0, 1);
  kernels::SmplArrays b;
  b.V = V;
  b.S = S;
  b.v_template.resize(size_t(V) * 3);
  for (float& x : b.v_template) x = 0.5f * u(rng);
  b.shapedirs.resize(size_t(V) * 3 * S);
  for (float& x : b.shapedirs) x = 0.02f * u(rng);
  b.posedirs.resize(size_t(V) * 3 * 207);
  for (float& x : b.posedirs) x = 0.002f * u(rng);
  b.J_regressor.assign(size_t(24) * V, 0.f);
  for (uint32_t j = 0; j < 24; ++j) {
    float sum = 0;
    for (int k = 0; k < 8; ++k) {
      float& r = b.J_regressor[size_t(j) * V + rng() % V];
      r += pos(rng);
      sum += r;
    }
    sum = 0;
    for (uint32_t v = 0; v < V; ++v) sum += b.J_regressor[size_t(j) * V + v];
    for (uint32_t v = 0; v < V; ++v) b.J_regressor[size_t(j) * V + v] /= sum;
  }
  b.weights.resize(size_t(V) * 24);
  for (uint32_t v = 0; v < V; ++v) {
    float sum = 0;
    for (uint32_t j = 0; j < 24; ++j) sum += b.weights[v * 24 + j] = std::pow(pos(rng), 4.f);
    for (uint32_t j = 0; j < 24; ++j) b.weights[v * 24 + j] /= sum;
  }
  b.parents.assign(kParents, kParents + 24);
  return b;
}

class SmplTest : public vmp_test::DeviceTest {};

void check_smpl(const kernels::SmplArrays& body, uint32_t frames, uint32_t seed) {
  engine::Device& dev = vmp_test::device();
  kernels::Gemm gemm(dev);
  kernels::SmplLayer layer(dev, gemm, body, frames);
  const uint32_t ldb = kernels::round_up4(body.S);
  auto d6 = vmp_test::random_uniform(size_t(frames) * 24 * 6, seed);
  auto betas = vmp_test::random_uniform(size_t(frames) * ldb, seed + 1, -2.f, 2.f);
  auto trans = vmp_test::random_uniform(size_t(frames) * 3, seed + 2);
  vmp_test::DeviceTensor t6(d6), tb(betas), tt(trans);
  engine::Stream s(dev);
  layer.record(s, frames, kernels::RotationInput::rot6d, t6.binding(), tb.binding(), tt.binding());
  s.submit_and_wait();
  std::vector<float> verts(size_t(frames) * body.V * 3), joints(size_t(frames) * 72);
  dev.download(layer.vertices(), 0, verts.data(), verts.size() * 4);
  dev.download(layer.joints(), 0, joints.data(), joints.size() * 4);
  std::vector<float> R(size_t(frames) * 24 * 9), want_v(verts.size()), want_j(joints.size());
  for (size_t i = 0; i < size_t(frames) * 24; ++i) kernels::rot6d_to_matrix(&d6[i * 6], &R[i * 9]);
  kernels::smpl_ref(body, frames, R.data(), betas.data(), trans.data(), want_v.data(), want_j.data());
  vmp_test::Tol tol;
  tol.abs = 1e-5;  // metres
  tol.rel = 0;
  const std::string what = "smpl V=" + std::to_string(body.V) + " frames=" + std::to_string(frames);
  EXPECT_TRUE(vmp_test::compare(verts, want_v, tol, what + " vertices"));
  EXPECT_TRUE(vmp_test::compare(joints, want_j, tol, what + " joints"));
}

TEST_F(SmplTest, DeviceMatchesReferenceOnRandomPosesShapesAndBatches) {
  check_smpl(random_body(6890, 10, 1), 1, 10);
  check_smpl(random_body(6890, 10, 2), 7, 20);
  check_smpl(random_body(300, 16, 3), 100, 30);
}

TEST_F(SmplTest, ZeroPoseZeroShapeGivesTheTemplateAndTranslationMovesEverything) {
  const kernels::SmplArrays body = random_body(500, 10, 4);
  kernels::Gemm gemm(dev());
  kernels::SmplLayer layer(dev(), gemm, body, 2);
  std::vector<float> aa(2 * 24 * 3, 0.f), betas(2 * 12, 0.f), trans = {0, 0, 0, 0.5f, -1.f, 2.f};
  vmp_test::DeviceTensor ta(aa), tb(betas), tt(trans);
  engine::Stream s(dev());
  layer.record(s, 2, kernels::RotationInput::axis_angle, ta.binding(), tb.binding(), tt.binding());
  s.submit_and_wait();
  std::vector<float> verts(2 * 500 * 3), joints(2 * 72);
  dev().download(layer.vertices(), 0, verts.data(), verts.size() * 4);
  dev().download(layer.joints(), 0, joints.data(), joints.size() * 4);
  for (uint32_t i = 0; i < 500 * 3; ++i) {
    // smplx's Rodrigues adds 1e-8 per component: a zero pose is identity to ~1e-8.
    ASSERT_NEAR(verts[i], body.v_template[i], 1e-6) << i;
    ASSERT_NEAR(verts[1500 + i], body.v_template[i] + trans[3 + i % 3], 1e-6) << i;
  }
  for (uint32_t j = 0; j < 24; ++j)
    for (int k = 0; k < 3; ++k) {
      double rest = 0;
      for (uint32_t v = 0; v < 500; ++v) rest += double(body.J_regressor[j * 500 + v]) * body.v_template[3 * v + k];
      EXPECT_NEAR(joints[3 * j + k], rest, 1e-6);
    }
}

TEST_F(SmplTest, RootRotationRotatesAndOneHotWeightsAreRigid) {
  kernels::SmplArrays body = random_body(400, 10, 5);
  std::fill(body.posedirs.begin(), body.posedirs.end(), 0.f);  // no correctives: pure skinning
  for (uint32_t v = 0; v < 400; ++v)
    for (uint32_t j = 0; j < 24; ++j) body.weights[v * 24 + j] = j == v % 24 ? 1.f : 0.f;
  kernels::Gemm gemm(dev());
  kernels::SmplLayer layer(dev(), gemm, body, 1);
  std::vector<float> aa(24 * 3, 0.f), betas(12, 0.f), trans(3, 0.f);
  aa[2] = float(M_PI / 2);       // root: Rz(90)
  aa[4 * 3 + 0] = 0.7f;          // left knee bends
  vmp_test::DeviceTensor ta(aa), tb(betas), tt(trans);
  engine::Stream s(dev());
  layer.record(s, 1, kernels::RotationInput::axis_angle, ta.binding(), tb.binding(), tt.binding());
  s.submit_and_wait();
  std::vector<float> verts(400 * 3), joints(72);
  dev().download(layer.vertices(), 0, verts.data(), verts.size() * 4);
  dev().download(layer.joints(), 0, joints.data(), joints.size() * 4);
  std::vector<float> R(24 * 9), want_v(verts.size()), want_j(72);
  for (int j = 0; j < 24; ++j) kernels::axis_angle_to_matrix(&aa[3 * j], &R[9 * j]);
  kernels::smpl_ref(body, 1, R.data(), betas.data(), trans.data(), want_v.data(), want_j.data());
  // Vertices bound to the root (v % 24 == 0) turn by Rz(90) about the root joint.
  double root[3] = {0, 0, 0};
  for (int k = 0; k < 3; ++k)
    for (uint32_t v = 0; v < 400; ++v) root[k] += double(body.J_regressor[v]) * body.v_template[3 * v + k];
  for (uint32_t v = 0; v < 400; v += 24) {
    const double x = body.v_template[3 * v] - root[0], y = body.v_template[3 * v + 1] - root[1];
    EXPECT_NEAR(verts[3 * v], root[0] - y, 1e-5);
    EXPECT_NEAR(verts[3 * v + 1], root[1] + x, 1e-5);
    EXPECT_NEAR(verts[3 * v + 2], body.v_template[3 * v + 2], 1e-5);
  }
  vmp_test::Tol tol;
  tol.abs = 1e-5;
  tol.rel = 0;
  EXPECT_TRUE(vmp_test::compare(verts, want_v, tol, "one-hot skinning"));
}

}  // namespace
