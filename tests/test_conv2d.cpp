// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "kernels/conv2d.h"
#include "tests/kernel_check.h"
#include "tests/skip.h"

namespace {

using kernels::Conv2d;
using kernels::Conv2dShape;
using vmp_test::Tensors;

class Conv2dTest : public vmp_test::DeviceTest, public ::testing::WithParamInterface<Conv2d::Variant> {
 protected:
  void SetUp() override {
    DeviceTest::SetUp();
    if (GetParam() != Conv2d::Variant::simple) {
      try {
        Conv2d c(dev(), GetParam());
      } catch (const std::exception& e) {
        VMP_SKIP("device", "no subgroup conv2d variant here: " << e.what());
      }
    }
  }
};

const float kNaN = std::numeric_limits<float>::quiet_NaN();

// x with its channel padding poisoned: a kernel that lets padding into a sum fails.
std::vector<float> random_nhwc4(uint32_t N, uint32_t H, uint32_t W, uint32_t C, uint32_t seed) {
  const uint32_t cp = kernels::round_up4(C);
  auto v = vmp_test::random_uniform(size_t(N) * H * W * cp, seed);
  for (size_t i = 0; i < v.size(); ++i)
    if (i % cp >= C) v[i] = kNaN;
  return v;
}

void check(const Conv2dShape& s, bool bias, bool residual, kernels::Activation act, Conv2d::Variant variant,
           uint32_t seed, bool act_after_residual = false) {
  const uint32_t ldo = kernels::round_up4(s.Cout);
  const size_t out_n = size_t(s.N) * s.Ho() * s.Wo() * ldo;
  auto w = vmp_test::random_uniform(size_t(s.Cout) * s.Cin * s.KH * s.KW, seed + 1, -0.3f, 0.3f);
  Tensors in = {random_nhwc4(s.N, s.H, s.W, s.Cin, seed), kernels::pack_conv_weight(w.data(), s),
                vmp_test::random_uniform(ldo, seed + 2), vmp_test::random_uniform(out_n, seed + 3)};
  std::ostringstream name;
  name << "conv2d N=" << s.N << " " << s.H << "x" << s.W << " " << s.Cin << "->" << s.Cout << " k" << s.KH << "x"
       << s.KW << " s" << s.stride << " p" << s.pad << " bias=" << bias << " res=" << residual
       << " act=" << int(act) << (act_after_residual ? " act after residual" : "");
  kernels::Epilogue ep;
  ep.act = act;
  ep.act_after_residual = act_after_residual;
  Conv2d conv(vmp_test::device(), variant);
  vmp_test::OpCase c{name.str(), in, {out_n}, {}};
  if (s.Cin * s.KH * s.KW > 500) c.tol.rel = c.tol.abs = 3e-5;
  auto r = vmp_test::matches_reference(
      c,
      [&](engine::Stream& st, const auto& ib, const auto& ob) {
        conv.record(st, s, ib[0], ib[1], bias ? &ib[2] : nullptr, residual ? &ib[3] : nullptr, ob[0], ep);
      },
      [&](const Tensors& ih, Tensors& oh) {
        std::fill(oh[0].begin(), oh[0].end(), 0.f);  // output channel padding is written as zero
        kernels::conv2d_ref(s, ih[0].data(), w.data(), bias ? ih[2].data() : nullptr,
                            residual ? ih[3].data() : nullptr, oh[0].data(), ep);
      });
  EXPECT_TRUE(r);
}

Conv2dShape shape(uint32_t N, uint32_t H, uint32_t W, uint32_t Cin, uint32_t Cout, uint32_t k, uint32_t stride) {
  Conv2dShape s;
  s.N = N;
  s.H = H;
  s.W = W;
  s.Cin = Cin;
  s.Cout = Cout;
  s.KH = s.KW = k;
  s.stride = stride;
  s.pad = k / 2;
  return s;
}

TEST_P(Conv2dTest, AwkwardShapes) {
  uint32_t seed = 1;
  for (const Conv2dShape& s : {shape(1, 1, 1, 3, 5, 3, 1), shape(1, 1, 1, 8, 8, 1, 1), shape(1, 7, 7, 32, 32, 3, 1),
                               shape(3, 13, 9, 6, 10, 3, 2), shape(2, 13, 9, 64, 64, 1, 1), shape(1, 9, 11, 3, 64, 3, 2),
                               shape(1, 7, 7, 256, 40, 3, 1), shape(1, 5, 5, 4, 4, 1, 2), shape(3, 8, 6, 36, 70, 3, 2),
                               // around the narrow kernel's bound, Cout <= 2 * subgroup size (16, 32 or 64)
                               shape(1, 23, 19, 32, 32, 3, 1), shape(2, 9, 7, 12, 17, 3, 1), shape(1, 6, 5, 8, 1, 3, 1),
                               shape(1, 11, 3, 20, 16, 1, 1), shape(1, 5, 13, 16, 33, 3, 1), shape(1, 4, 4, 8, 63, 3, 1),
                               // the short tiles (at most 4 or 16 output pixels; wider than the narrow kernel)
                               shape(1, 2, 2, 36, 70, 1, 1), shape(1, 1, 1, 40, 131, 1, 1), shape(3, 2, 3, 20, 67, 3, 2),
                               shape(1, 3, 5, 52, 97, 3, 1), shape(1, 17, 1, 12, 65, 1, 1), shape(1, 2, 2, 64, 1, 2, 1),
                               shape(1, 3, 3, 28, 30, 1, 1)})
    check(s, true, false, kernels::Activation::none, GetParam(), seed += 10);
}

TEST_P(Conv2dTest, FusedBiasReluAndResidual) {
  uint32_t seed = 500;
  for (bool res : {false, true})
    for (auto act : {kernels::Activation::none, kernels::Activation::relu}) {
      check(shape(2, 11, 7, 32, 48, 3, 1), true, res, act, GetParam(), seed += 10);
      check(shape(1, 14, 14, 64, 32, 1, 1), false, res, act, GetParam(), seed += 10);
    }
  // ReLU(conv + identity), the ResNet/HRNet block ending.
  check(shape(2, 11, 7, 32, 32, 3, 1), true, true, kernels::Activation::relu, GetParam(), 900, true);
}

TEST_P(Conv2dTest, FoldedBatchNormMatchesConvThenBatchNorm) {
  const Conv2dShape s = shape(2, 9, 7, 12, 20, 3, 1);
  const uint32_t per = s.Cin * s.KH * s.KW, ldo = kernels::round_up4(s.Cout);
  auto w = vmp_test::random_uniform(size_t(s.Cout) * per, 1, -0.3f, 0.3f);
  std::vector<float> b = vmp_test::random_uniform(s.Cout, 2);
  kernels::BatchNorm bn;
  bn.gamma = vmp_test::random_uniform(s.Cout, 3, 0.5f, 1.5f);
  bn.beta = vmp_test::random_uniform(s.Cout, 4);
  bn.mean = vmp_test::random_uniform(s.Cout, 5);
  bn.var = vmp_test::random_uniform(s.Cout, 6, 0.2f, 2.f);
  auto x = random_nhwc4(s.N, s.H, s.W, s.Cin, 7);
  // Unfolded on the CPU: conv, then BN, then ReLU.
  const size_t out_n = size_t(s.N) * s.Ho() * s.Wo() * ldo;
  std::vector<float> conv(out_n, kNaN), want(out_n, 0.f);  // padding channels come out zero
  kernels::conv2d_ref(s, x.data(), w.data(), b.data(), nullptr, conv.data(), {});
  for (size_t i = 0; i < out_n; ++i) {
    const uint32_t co = i % ldo;
    if (co >= s.Cout) continue;
    const double y = (conv[i] - bn.mean[co]) / std::sqrt(double(bn.var[co]) + bn.eps) * bn.gamma[co] + bn.beta[co];
    want[i] = static_cast<float>(std::max(0.0, y));
  }
  std::vector<float> wf = w, bf = b;
  kernels::fold_batchnorm(wf, bf, bn, s.Cout);
  Conv2d op(dev(), GetParam());
  kernels::Epilogue relu;
  relu.act = kernels::Activation::relu;
  vmp_test::OpCase c{"conv + folded BN", {x, kernels::pack_conv_weight(wf.data(), s), bf}, {out_n}, {}};
  auto r = vmp_test::matches_reference(
      c, [&](engine::Stream& st, const auto& ib, const auto& ob) { op.record(st, s, ib[0], ib[1], &ib[2], nullptr, ob[0], relu); },
      [&](const Tensors&, Tensors& oh) { oh[0] = want; });
  EXPECT_TRUE(r);
}

INSTANTIATE_TEST_SUITE_P(Variants, Conv2dTest,
                         ::testing::Values(Conv2d::Variant::subgroup, Conv2d::Variant::subgroup_full_width,
                                           Conv2d::Variant::simple),
                         [](const auto& p) {
                           return std::string(p.param == Conv2d::Variant::subgroup            ? "subgroup"
                                              : p.param == Conv2d::Variant::subgroup_full_width ? "subgroup_full_width"
                                                                                                : "simple");
                         });

}  // namespace
