// SPDX-License-Identifier: MIT
// The first kernels, scaled_add and copy, against their CPU references; and the test helper's own
// checks (guards, poison, NaN positions), which every later kernel test relies on.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "kernels/copy.h"
#include "kernels/scaled_add.h"
#include "tests/kernel_check.h"
#include "vmp_shaders.h"

namespace {

using vmp_test::OpCase;
using vmp_test::Tensors;

class ElementwiseTest : public vmp_test::DeviceTest, public ::testing::WithParamInterface<size_t> {};

// 1, primes, not multiples of 4 or of the 256 floats a workgroup covers, and one needing more than
// 65535 workgroups so the folded 2-D grid is exercised.
const size_t kSizes[] = {1, 7, 1000003, 65536u * 256u + 13u};

TEST_P(ElementwiseTest, ScaledAddMatchesReference) {
  const size_t n = GetParam();
  const float alpha = 0.75f, beta = -1.5f;
  kernels::ScaledAdd op(dev());
  OpCase c{"scaled_add n=" + std::to_string(n),
           {vmp_test::random_uniform(n, 11), vmp_test::random_uniform(n, 12)},
           {n},
           {}};
  EXPECT_TRUE(vmp_test::matches_reference(
      c,
      [&](engine::Stream& s, const auto& in, const auto& out) {
        op.record(s, in[0], in[1], out[0], static_cast<uint32_t>(n), alpha, beta);
      },
      [&](const Tensors& in, Tensors& out) { kernels::scaled_add_ref(in[0].data(), in[1].data(), out[0].data(), n, alpha, beta); }));
}

TEST_P(ElementwiseTest, ScaledAddWithRelu6MatchesReference) {
  // TFLite's ADD with a fused RELU6 (BlazePose's residual blocks): sums past 6 and below 0 clamp.
  const size_t n = GetParam();
  kernels::ScaledAdd op(dev());
  OpCase c{"scaled_add relu6 n=" + std::to_string(n),
           {vmp_test::random_uniform(n, 13, -5.f, 5.f), vmp_test::random_uniform(n, 14, -5.f, 5.f)},
           {n},
           {}};
  EXPECT_TRUE(vmp_test::matches_reference(
      c,
      [&](engine::Stream& s, const auto& in, const auto& out) {
        op.record(s, in[0], in[1], out[0], static_cast<uint32_t>(n), 1.f, 1.f, kernels::Activation::relu6);
      },
      [&](const Tensors& in, Tensors& out) {
        kernels::scaled_add_ref(in[0].data(), in[1].data(), out[0].data(), n, 1.f, 1.f, kernels::Activation::relu6);
      }));
}

TEST_P(ElementwiseTest, CopyMatchesReference) {
  const size_t n = GetParam();
  kernels::Copy op(dev());
  OpCase c{"copy n=" + std::to_string(n), {vmp_test::random_uniform(n, 21)}, {n}, {0, 0, 0}};
  EXPECT_TRUE(vmp_test::matches_reference(
      c, [&](engine::Stream& s, const auto& in, const auto& out) { op.record(s, in[0], out[0], static_cast<uint32_t>(n)); },
      [&](const Tensors& in, Tensors& out) { kernels::copy_ref(in[0].data(), out[0].data(), n); }));
}

INSTANTIATE_TEST_SUITE_P(Sizes, ElementwiseTest, ::testing::ValuesIn(kSizes));

class ElementwiseEdgeTest : public vmp_test::DeviceTest {};

TEST_F(ElementwiseEdgeTest, NanAndInfPropagateLikeTheReference) {
  const size_t n = 37;
  auto x = vmp_test::random_uniform(n, 5), y = vmp_test::random_uniform(n, 6);
  x[3] = std::numeric_limits<float>::quiet_NaN();
  y[10] = std::numeric_limits<float>::infinity();
  x[20] = -std::numeric_limits<float>::infinity();
  kernels::ScaledAdd op(dev());
  OpCase c{"scaled_add nan/inf", {x, y}, {n}, {}};
  EXPECT_TRUE(vmp_test::matches_reference(
      c, [&](engine::Stream& s, const auto& in, const auto& out) { op.record(s, in[0], in[1], out[0], n, 2.f, 3.f); },
      [&](const Tensors& in, Tensors& out) { kernels::scaled_add_ref(in[0].data(), in[1].data(), out[0].data(), n, 2.f, 3.f); }));
}

TEST_F(ElementwiseEdgeTest, ZeroCountWritesNothing) {
  // The warm-up convention: all-zero push constants must not write.
  vmp_test::DeviceTensor x(vmp_test::random_uniform(8, 1));
  vmp_test::GuardedOutput out(8);
  kernels::Copy op(dev());
  engine::Stream s(dev());
  s.dispatch(dev().pipeline(engine::PipelineDesc{&shaders::copy,
                                                 {engine::BindingKind::texel_rgba32f, engine::BindingKind::storage},
                                                 4,
                                                 {64, 1, 1},
                                                 {}}),
             {x.binding(), out.binding()}, kernels::Copy::Push{0}, {1, 1, 1});
  s.submit_and_wait();
  for (float v : out.download()) EXPECT_TRUE(std::isnan(v)) << "poison must be untouched";
  EXPECT_TRUE(out.guards_intact());
}

class HelperTest : public vmp_test::DeviceTest {};

TEST_F(HelperTest, GuardWordsCatchAWritePastTheEnd) {
  const size_t n = 10;
  vmp_test::DeviceTensor x(vmp_test::random_uniform(n + 8, 1));
  vmp_test::GuardedOutput out(n);
  kernels::Copy op(dev());
  engine::Stream s(dev());
  // Bind the whole buffer, guards included, and write 3 floats past the output's end.
  engine::Binding whole = out.binding_with_guards();
  engine::Binding past{whole.buffer, out.binding().offset, whole.range - out.binding().offset};
  op.record(s, x.binding(), past, static_cast<uint32_t>(n + 3));
  s.submit_and_wait();
  auto r = out.guards_intact();
  EXPECT_FALSE(r);
  EXPECT_NE(std::string(r.message()).find("after the output"), std::string::npos) << r.message();
}

TEST_F(HelperTest, UnwrittenOutputsFailThroughThePoison) {
  OpCase c{"writes nothing", {vmp_test::random_uniform(4, 1)}, {4}, {}};
  auto r = vmp_test::matches_reference(
      c, [](engine::Stream&, const auto&, const auto&) {}, [](const Tensors& in, Tensors& out) { out[0] = in[0]; });
  EXPECT_FALSE(r);
}

TEST(HelperCompare, NanPositionsMustMatchAndTolerancesApply) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  EXPECT_TRUE(vmp_test::compare({1.f, nan, inf}, {1.f, nan, inf}, {}));
  EXPECT_FALSE(vmp_test::compare({1.f, 2.f}, {1.f, nan}, {}));
  EXPECT_FALSE(vmp_test::compare({1.f, nan}, {1.f, 2.f}, {}));
  EXPECT_FALSE(vmp_test::compare({inf}, {-inf}, {}));
  EXPECT_FALSE(vmp_test::compare({1.f}, {1.f, 2.f}, {}));
  EXPECT_TRUE(vmp_test::compare({1.000001f}, {1.f}, {}));
  EXPECT_FALSE(vmp_test::compare({1.001f}, {1.f}, {}));
  vmp_test::Tol loose{1e-4, 1e-2, 0};
  EXPECT_TRUE(vmp_test::compare({1.001f}, {1.f}, loose));
}

}  // namespace
