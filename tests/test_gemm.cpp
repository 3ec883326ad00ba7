// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "engine/error.h"
#include "kernels/gemm.h"
#include "tests/kernel_check.h"
#include "tests/skip.h"

namespace {

using kernels::Activation;
using kernels::Gemm;
using kernels::GemmShape;
using vmp_test::Tensors;

struct Case {
  uint32_t M, N, K;
  bool kn = false;
  Activation act = Activation::none;
  bool bias = false, residual = false;
  uint32_t batch0 = 1, batch1 = 1;
  uint32_t pad = 0;  // extra row padding (floats, multiple of 4) on every matrix
  float alpha = 1.f;
};

std::string describe(const Case& c, Gemm::Variant v) {
  std::ostringstream s;
  s << (v == Gemm::Variant::subgroup ? "subgroup" : "simple") << " M=" << c.M << " N=" << c.N << " K=" << c.K
    << (c.kn ? " B[K,N]" : " B[N,K]") << " act=" << int(c.act) << " bias=" << c.bias << " res=" << c.residual
    << " batch=" << c.batch0 << "x" << c.batch1 << " pad=" << c.pad << " alpha=" << c.alpha;
  return s.str();
}

void run_case(const Case& c, Gemm::Variant variant, uint32_t seed) {
  engine::Device& dev = vmp_test::device();
  Gemm gemm(dev, variant);
  GemmShape sh;
  sh.M = c.M;
  sh.N = c.N;
  sh.K = c.K;
  sh.batch[0] = c.batch0;
  sh.batch[1] = c.batch1;
  sh.b_is_kn = c.kn;
  const uint32_t lda = kernels::round_up4(c.K) + c.pad;
  const uint32_t ldb = kernels::round_up4(c.kn ? c.N : c.K) + c.pad;
  const uint32_t ldc = kernels::round_up4(c.N) + c.pad;
  const uint32_t b_rows = c.kn ? c.K : c.N;
  // Batches laid out [batch0][batch1][rows][ld], the way attention heads are.
  const uint32_t sa1 = c.M * lda, sa0 = sa1 * c.batch1;
  const uint32_t sb1 = b_rows * ldb, sb0 = sb1 * c.batch1;
  const uint32_t sc1 = c.M * ldc, sc0 = sc1 * c.batch1;
  const size_t a_n = size_t(sa0) * c.batch0, b_n = size_t(sb0) * c.batch0, c_n = size_t(sc0) * c.batch0;

  Tensors inputs = {vmp_test::random_uniform(a_n, seed), vmp_test::random_uniform(b_n, seed + 1),
                    vmp_test::random_uniform(kernels::round_up4(c.N), seed + 2), vmp_test::random_uniform(c_n, seed + 3)};
  // Row padding holds NaN: a kernel that lets padding leak into a sum fails.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  auto poison_padding = [&](std::vector<float>& v, uint32_t ld, uint32_t width) {
    for (size_t i = 0; i < v.size(); ++i)
      if (i % ld >= width) v[i] = nan;
  };
  poison_padding(inputs[0], lda, c.K);
  poison_padding(inputs[1], ldb, c.kn ? c.N : c.K);

  vmp_test::OpCase oc{describe(c, variant), inputs, {c_n}, {}};
  if (c.K >= 512) oc.tol.rel = 3e-5;  // long float sums
  const uint32_t c_bs[3] = {sc0, sc1, 0};
  auto result = vmp_test::matches_reference(
      oc,
      [&](engine::Stream& s, const std::vector<engine::Binding>& in, const std::vector<engine::Binding>& out) {
        kernels::MatrixView a{in[0], 0, lda, {sa0, sa1, 0}};
        kernels::MatrixView b{in[1], 0, ldb, {sb0, sb1, 0}};
        kernels::MatrixView cv{out[0], 0, ldc, {sc0, sc1, 0}};
        kernels::Epilogue ep;
        ep.act = c.act;
        ep.alpha = c.alpha;
        ep.gain = c.act == Activation::leaky_gain ? std::sqrt(2.f) : 1.f;
        gemm.record(s, sh, a, b, cv, c.bias ? &in[2] : nullptr, c.residual ? &in[3] : nullptr, ep);
      },
      [&](const Tensors& in, Tensors& out) {
        std::fill(out[0].begin(), out[0].end(), nan);  // padding is never written
        kernels::HostMatrix a{in[0].data(), 0, lda, {sa0, sa1, 0}};
        kernels::HostMatrix b{in[1].data(), 0, ldb, {sb0, sb1, 0}};
        kernels::Epilogue ep;
        ep.act = c.act;
        ep.alpha = c.alpha;
        ep.gain = c.act == Activation::leaky_gain ? std::sqrt(2.f) : 1.f;
        kernels::gemm_ref(sh, a, b, out[0].data(), 0, ldc, c_bs, c.bias ? in[2].data() : nullptr,
                          c.residual ? in[3].data() : nullptr, ep);
      });
  EXPECT_TRUE(result);
}

class GemmTest : public vmp_test::DeviceTest, public ::testing::WithParamInterface<Gemm::Variant> {
 protected:
  void SetUp() override {
    DeviceTest::SetUp();
    if (GetParam() == Gemm::Variant::subgroup) {
      try {
        Gemm g(dev(), Gemm::Variant::subgroup);
      } catch (const std::exception& e) {
        VMP_SKIP("device", "no subgroup GEMM variant here: " << e.what());
      }
    }
  }
};

TEST_P(GemmTest, AwkwardShapesWeightLayout) {
  const Case cases[] = {{1, 1, 1},      {7, 13, 5},    {37, 67, 157},  {16, 32, 4},     {129, 33, 64},
                        {17, 1024, 3},  {3, 257, 256}, {64, 256, 256}, {250, 96, 1024}, {33, 31, 2, false, Activation::none, false, false, 1, 1, 8}};
  uint32_t seed = 100;
  for (const Case& c : cases) run_case(c, GetParam(), seed += 10);
}

TEST_P(GemmTest, AwkwardShapesKNLayout) {
  const Case cases[] = {{1, 1, 1, true}, {7, 13, 5, true}, {37, 67, 157, true}, {64, 64, 63, true}, {5, 300, 17, true}};
  uint32_t seed = 200;
  for (const Case& c : cases) run_case(c, GetParam(), seed += 10);
}

TEST_P(GemmTest, FusedEpilogues) {
  uint32_t seed = 300;
  for (Activation act : {Activation::none, Activation::relu, Activation::gelu, Activation::leaky_gain})
    for (bool res : {false, true}) {
      Case c{45, 70, 29};
      c.act = act;
      c.bias = true;
      c.residual = res;
      c.alpha = 0.5f;
      run_case(c, GetParam(), seed += 10);
    }
}

TEST_P(GemmTest, BatchedLikeAttentionHeads) {
  uint32_t seed = 400;
  run_case({19, 19, 64, false, Activation::none, false, false, 3, 4, 0, 0.125f}, GetParam(), seed);
  run_case({19, 64, 19, true, Activation::none, false, false, 3, 4, 0}, GetParam(), seed + 10);
  run_case({1, 1, 8, false, Activation::none, false, false, 2, 1, 4}, GetParam(), seed + 20);
}

TEST_P(GemmTest, LinearHelperMatchesPyTorchLayout) {
  // y = x W^T + b with W stored [out, in], as a PyTorch state_dict stores it.
  const uint32_t M = 10, K = 157, N = 256, ldk = kernels::round_up4(K);
  auto x = vmp_test::random_uniform(M * ldk, 1), w = vmp_test::random_uniform(N * ldk, 2), b = vmp_test::random_uniform(N, 3);
  Gemm gemm(dev(), GetParam());
  vmp_test::OpCase oc{"linear 157->256", {x, w, b}, {M * N}, {}};
  EXPECT_TRUE(vmp_test::matches_reference(
      oc,
      [&](engine::Stream& s, const auto& in, const auto& out) {
        kernels::LinearArgs la{M, N, K, in[0], in[1], out[0]};
        la.bias = &in[2];
        kernels::record_linear(gemm, s, la);
      },
      [&](const Tensors& in, Tensors& out) {
        for (uint32_t m = 0; m < M; ++m)
          for (uint32_t n = 0; n < N; ++n) {
            double acc = in[2][n];
            for (uint32_t k = 0; k < K; ++k) acc += double(in[0][m * ldk + k]) * in[1][n * ldk + k];
            out[0][m * N + n] = static_cast<float>(acc);
          }
      }));
}

TEST_P(GemmTest, LinearLayerWithTransposedWeights) {
  // kernels::Linear takes the PyTorch [out, in] weight and keeps it transposed on the device.
  for (uint32_t K : {1u, 157u, 256u})
    for (uint32_t N : {1u, 7u, 256u}) {
      const uint32_t M = 13, ldk = kernels::round_up4(K), ldn = kernels::round_up4(N);
      auto w = vmp_test::random_uniform(size_t(N) * K, 20 + K + N), b = vmp_test::random_uniform(N, 30 + N);
      auto x = vmp_test::random_uniform(size_t(M) * ldk, 40 + K);
      auto r = vmp_test::random_uniform(size_t(M) * ldn, 50 + N);
      Gemm gemm(dev(), GetParam());
      kernels::Linear lin(dev(), gemm, K, N, w.data(), b.data());
      kernels::Epilogue ep;
      ep.act = Activation::gelu;
      vmp_test::OpCase oc{"Linear " + std::to_string(K) + "->" + std::to_string(N), {x, r}, {size_t(M) * ldn}, {}};
      auto result = vmp_test::matches_reference(
          oc, [&](engine::Stream& s, const auto& in, const auto& out) { lin.record(s, M, in[0], out[0], ep, &in[1]); },
          [&](const Tensors& in, Tensors& out) {
            for (uint32_t m = 0; m < M; ++m)
              for (uint32_t n = 0; n < ldn; ++n) {
                if (n >= N) {
                  out[0][m * ldn + n] = std::numeric_limits<float>::quiet_NaN();  // never written
                  continue;
                }
                double acc = b[n];
                for (uint32_t k = 0; k < K; ++k) acc += double(in[0][m * ldk + k]) * w[size_t(n) * K + k];
                out[0][m * ldn + n] = kernels::activate_ref(static_cast<float>(acc), ep) + in[1][m * ldn + n];
              }
          });
      EXPECT_TRUE(result);
    }
}

TEST_P(GemmTest, NanAndInfPropagate) {
  const uint32_t M = 9, N = 12, K = 8;
  auto a = vmp_test::random_uniform(M * K, 1), b = vmp_test::random_uniform(N * K, 2);
  a[3 * K + 2] = std::numeric_limits<float>::quiet_NaN();           // row 3 becomes NaN
  b[5 * K + 1] = std::numeric_limits<float>::infinity();            // column 5 becomes +-Inf or NaN
  Gemm gemm(dev(), GetParam());
  vmp_test::OpCase oc{"gemm nan/inf", {a, b}, {M * N}, {}};
  EXPECT_TRUE(vmp_test::matches_reference(
      oc,
      [&](engine::Stream& s, const auto& in, const auto& out) {
        kernels::record_linear(gemm, s, kernels::LinearArgs{M, N, K, in[0], in[1], out[0]});
      },
      [&](const Tensors& in, Tensors& out) {
        GemmShape sh;
        sh.M = M;
        sh.N = N;
        sh.K = K;
        const uint32_t zero[3] = {0, 0, 0};
        kernels::gemm_ref(sh, {in[0].data(), 0, K, {0, 0, 0}}, {in[1].data(), 0, K, {0, 0, 0}}, out[0].data(), 0, N,
                          zero, nullptr, nullptr, {});
      }));
}

TEST_P(GemmTest, RejectsUnalignedStrides) {
  Gemm gemm(dev(), GetParam());
  engine::Buffer buf(dev(), 4096, engine::MemoryKind::device, "g");
  engine::Stream s(dev());
  GemmShape sh;
  sh.M = 2;
  sh.N = 2;
  sh.K = 3;
  kernels::MatrixView bad{buf.all(), 0, 3};
  kernels::MatrixView ok{buf.all(), 0, 4};
  EXPECT_THROW(gemm.record(s, sh, bad, ok, ok), engine::Error);
}

INSTANTIATE_TEST_SUITE_P(Variants, GemmTest, ::testing::Values(Gemm::Variant::subgroup, Gemm::Variant::simple),
                         [](const auto& p) {
                           return std::string(p.param == Gemm::Variant::subgroup ? "subgroup" : "simple");
                         });

}  // namespace
