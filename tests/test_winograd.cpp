// SPDX-License-Identifier: MIT
// Winograd F(2x2, 3x3) against the direct convolution's CPU reference (conv2d_ref, in double), at the
// tolerances of the direct kernel's own test, on awkward shapes: odd and 1-pixel images (tiles over the
// edge), padding 0 and 1, ragged channel counts whose padding is NaN, batches, every epilogue.
#include <gtest/gtest.h>

#include <limits>
#include <sstream>

#include "engine/executor.h"
#include "engine/graph.h"
#include "kernels/conv2d.h"
#include "kernels/winograd.h"
#include "tests/kernel_check.h"

namespace {

using kernels::Conv2dShape;
using vmp_test::Tensors;

const float kNaN = std::numeric_limits<float>::quiet_NaN();

class WinogradTest : public vmp_test::DeviceTest {};

Conv2dShape shape(uint32_t N, uint32_t H, uint32_t W, uint32_t Cin, uint32_t Cout, uint32_t pad = 1) {
  Conv2dShape s;
  s.N = N, s.H = H, s.W = W, s.Cin = Cin, s.Cout = Cout, s.pad = pad;
  return s;
}

void check(const Conv2dShape& s, bool bias, bool residual, kernels::Activation act, uint32_t seed,
           bool act_after_residual = false) {
  const uint32_t cp = kernels::round_up4(s.Cin), ldo = kernels::round_up4(s.Cout);
  const size_t out_n = size_t(s.N) * s.Ho() * s.Wo() * ldo;
  auto x = vmp_test::random_uniform(size_t(s.N) * s.H * s.W * cp, seed);
  for (size_t i = 0; i < x.size(); ++i)
    if (i % cp >= s.Cin) x[i] = kNaN;  // channel padding must never reach a sum
  auto w = vmp_test::random_uniform(size_t(s.Cout) * s.Cin * 9, seed + 1, -0.3f, 0.3f);
  Tensors in = {x, kernels::pack_winograd_weight(w.data(), s), vmp_test::random_uniform(ldo, seed + 2),
                vmp_test::random_uniform(out_n, seed + 3)};
  std::ostringstream name;
  name << "winograd N=" << s.N << " " << s.H << "x" << s.W << " " << s.Cin << "->" << s.Cout << " p" << s.pad
       << " bias=" << bias << " res=" << residual << " act=" << int(act) << (act_after_residual ? " act after residual" : "");
  kernels::Epilogue ep;
  ep.act = act;
  ep.act_after_residual = act_after_residual;
  kernels::WinogradConv3x3 conv(vmp_test::device());
  engine::Buffer scratch(vmp_test::device(), kernels::WinogradConv3x3::scratch_bytes(s), engine::MemoryKind::device,
                         "winograd scratch");
  vmp_test::OpCase c{name.str(), in, {out_n}, {}};
  if (s.Cin * 9 > 500) c.tol.rel = c.tol.abs = 3e-5;  // as the direct kernel's test
  auto r = vmp_test::matches_reference(
      c,
      [&](engine::Stream& st, const auto& ib, const auto& ob) {
        conv.record(st, s, ib[0], ib[1], bias ? &ib[2] : nullptr, residual ? &ib[3] : nullptr, ob[0], scratch.all(), ep);
      },
      [&](const Tensors& ih, Tensors& oh) {
        std::fill(oh[0].begin(), oh[0].end(), 0.f);  // output channel padding is written as zero
        kernels::conv2d_ref(s, ih[0].data(), w.data(), bias ? ih[2].data() : nullptr,
                            residual ? ih[3].data() : nullptr, oh[0].data(), ep);
      });
  EXPECT_TRUE(r);
}

TEST_F(WinogradTest, AwkwardShapesMatchTheDirectReference) {
  uint32_t seed = 1;
  for (const Conv2dShape& s :
       {shape(1, 1, 1, 3, 5), shape(1, 2, 2, 4, 4), shape(1, 7, 7, 32, 32), shape(3, 13, 9, 6, 10),
        shape(1, 7, 7, 256, 40), shape(2, 9, 7, 12, 17), shape(1, 6, 5, 8, 1), shape(1, 5, 13, 16, 33),
        shape(1, 4, 4, 8, 63), shape(1, 23, 19, 32, 32), shape(2, 3, 3, 5, 7, 0), shape(1, 8, 11, 12, 12, 0),
        shape(1, 17, 1, 4, 8), shape(1, 1, 17, 7, 3)})
    check(s, true, false, kernels::Activation::none, seed += 10);
}

TEST_F(WinogradTest, FusedBiasReluAndResidual) {
  uint32_t seed = 500;
  for (bool res : {false, true})
    for (auto act : {kernels::Activation::none, kernels::Activation::relu}) {
      check(shape(2, 11, 7, 32, 48), true, res, act, seed += 10);
      check(shape(1, 14, 14, 64, 30), false, res, act, seed += 10);
    }
  check(shape(2, 11, 7, 32, 32), true, true, kernels::Activation::relu, 900, true);  // ReLU(conv + identity)
}

TEST_F(WinogradTest, RefusesWhatItDoesNotCompute) {
  Conv2dShape s = shape(1, 8, 8, 4, 4);
  s.stride = 2;
  EXPECT_FALSE(kernels::winograd_applies(s));
  s = shape(1, 8, 8, 4, 4, 2);
  EXPECT_FALSE(kernels::winograd_applies(s));
  s = shape(1, 8, 8, 4, 4);
  s.KH = s.KW = 1;
  s.pad = 0;
  EXPECT_FALSE(kernels::winograd_applies(s));
  std::vector<float> w(16);
  EXPECT_NE(vmp_test::error_of([&] { kernels::pack_winograd_weight(w.data(), s); }), "");
  EXPECT_TRUE(kernels::winograd_applies(shape(1, 8, 8, 4, 4)));
  EXPECT_TRUE(kernels::winograd_applies(shape(1, 1, 1, 4, 4)));  // padding makes a 1x1 image 3x3
  EXPECT_FALSE(kernels::winograd_applies(shape(1, 1, 1, 4, 4, 0)));
}

// The conv2d graph op takes Winograd where it is preferred (wide layers): a whole graph node so
// chosen, with bias, a residual and ReLU after it, against the direct reference.
TEST_F(WinogradTest, Conv2dGraphOpTakesItForWideLayers) {
  const Conv2dShape s = shape(4, 15, 16, 256, 258);  // 256 tiles
  ASSERT_TRUE(kernels::winograd_preferred(dev().caps(), s));
  EXPECT_FALSE(kernels::winograd_preferred(dev().caps(), shape(2, 11, 9, 64, 64)));
  EXPECT_FALSE(kernels::winograd_preferred(dev().caps(), shape(1, 7, 7, 256, 256)));  // 16 tiles
  EXPECT_FALSE(kernels::winograd_preferred(dev().caps(), shape(4, 15, 15, 256, 256, 0)));  // 196 tiles
  const auto x = vmp_test::random_uniform(size_t(s.N) * s.H * s.W * s.Cin, 71);
  const auto w = vmp_test::random_uniform(size_t(s.Cout) * s.Cin * 9, 72, -0.05f, 0.05f);
  const auto b = vmp_test::random_uniform(s.Cout, 73);
  const auto r = vmp_test::random_uniform(size_t(s.N) * s.Ho() * s.Wo() * s.Cout, 74);
  engine::Graph g;
  const engine::TensorId tx = g.input("x", {s.N, s.H, s.W, s.Cin}), tw = g.weight("w", {s.Cout, s.Cin, 3, 3}),
                         tb = g.weight("b", {s.Cout}), tr = g.input("r", {s.N, s.Ho(), s.Wo(), s.Cout}),
                         ty = g.tensor("y", {s.N, s.Ho(), s.Wo(), s.Cout});
  engine::Attributes a;
  a.numbers = {{"bias", 1}, {"residual", 1}, {"act_after_residual", 1}};
  a.strings = {{"act", "relu"}};
  g.add("conv2d", {tx, tw, tb, tr}, {ty}, a, "wide conv");
  g.mark_output(ty);
  const std::map<std::string, std::vector<float>> weights = {{"w", w}, {"b", b}};
  engine::Executor ex(dev(), g, vmp_test::ops(), [&](const engine::TensorDesc& d) { return weights.at(d.name); });
  ex.set_input("x", x);
  ex.set_input("r", r);
  ex.run();
  // The reference on the channel-padded layout conv2d_ref reads and writes (258 is not a multiple of 4).
  const uint32_t ldo = kernels::round_up4(s.Cout);
  std::vector<float> padded_r(size_t(s.N) * s.Ho() * s.Wo() * ldo, 0.f), out(padded_r.size(), 0.f);
  for (size_t p = 0; p < size_t(s.N) * s.Ho() * s.Wo(); ++p)
    for (uint32_t c = 0; c < s.Cout; ++c) padded_r[p * ldo + c] = r[p * s.Cout + c];
  kernels::Epilogue ep;
  ep.act = kernels::Activation::relu;
  ep.act_after_residual = true;
  kernels::conv2d_ref(s, x.data(), w.data(), b.data(), padded_r.data(), out.data(), ep);
  std::vector<float> want;
  for (size_t p = 0; p < size_t(s.N) * s.Ho() * s.Wo(); ++p)
    for (uint32_t c = 0; c < s.Cout; ++c) want.push_back(out[p * ldo + c]);
  vmp_test::Tol tol;
  tol.abs = tol.rel = 3e-5;
  EXPECT_TRUE(vmp_test::compare(ex.output("y"), want, tol, "conv2d node by Winograd"));
}

}  // namespace
