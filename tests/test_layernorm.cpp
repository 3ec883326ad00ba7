// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "kernels/layernorm.h"
#include "tests/kernel_check.h"

namespace {

using kernels::NormMode;
using vmp_test::Tensors;

class LayerNormTest : public vmp_test::DeviceTest {};

void check(uint32_t rows, uint32_t C, NormMode mode, bool residual, uint32_t rows_per_sample, uint32_t seed,
           float offset = 0.f, uint32_t residual_repeat = 1) {
  kernels::LayerNormArgs a;
  a.residual_repeat = residual_repeat;
  a.rows = rows;
  a.C = C;
  a.ldx = C + 8;  // padded rows
  a.ldo = C + 4;
  a.mode = mode;
  a.eps = mode == NormMode::rms ? 1e-8f : 1e-5f;
  a.rows_per_sample = rows_per_sample;
  const uint32_t samples = (rows + rows_per_sample - 1) / rows_per_sample;
  if (mode == NormMode::adain) {
    a.gamma_off = 0;
    a.beta_off = C;
    a.mod_ld = 2 * C;  // [S, 2C] = chunk(Linear(w), 2)
  } else {
    a.gamma_off = 0;
    a.beta_off = C;
  }
  const size_t mod_n = mode == NormMode::adain ? size_t(samples) * 2 * C : 2 * C;
  // An offset tests the two-pass variance (a one-pass E[x^2] - E[x]^2 loses it).
  Tensors in = {vmp_test::random_uniform(size_t(rows) * a.ldx, seed, offset - 1.f, offset + 1.f),
                vmp_test::random_uniform(size_t(rows / residual_repeat) * a.ldx, seed + 1),
                vmp_test::random_uniform(mod_n, seed + 2)};
  std::ostringstream name;
  name << "layernorm rows=" << rows << " C=" << C << " mode=" << int(mode) << " residual=" << residual
       << " rows_per_sample=" << rows_per_sample << " offset=" << offset << " residual_repeat=" << residual_repeat;
  kernels::LayerNorm op(vmp_test::device());
  vmp_test::OpCase c{name.str(), in, {size_t(rows) * a.ldo}, {}};
  if (offset != 0.f) c.tol.abs = c.tol.rel = 1e-4;  // |x| ~ 100: fp32 sums carry 1e-7 * 100
  auto r = vmp_test::matches_reference(
      c,
      [&](engine::Stream& s, const auto& ib, const auto& ob) {
        kernels::LayerNormArgs d = a;
        d.x = ib[0];
        d.out = ob[0];
        d.residual = residual ? &ib[1] : nullptr;
        d.gamma = d.beta = &ib[2];
        op.record(s, d);
      },
      [&](const Tensors& ih, Tensors& oh) {
        std::fill(oh[0].begin(), oh[0].end(), std::numeric_limits<float>::quiet_NaN());  // padding untouched
        kernels::layernorm_ref(a, ih[0].data(), residual ? ih[1].data() : nullptr, ih[2].data(), ih[2].data(),
                               oh[0].data());
      });
  EXPECT_TRUE(r);
}

TEST_F(LayerNormTest, AllModesAwkwardShapes) {
  uint32_t seed = 1;
  for (NormMode mode : {NormMode::affine, NormMode::plain, NormMode::adain, NormMode::rms})
    for (uint32_t rows : {1u, 7u, 18u, 131u})
      for (uint32_t C : {4u, 12u, 36u, 256u, 1028u})
        for (bool res : {false, true}) check(rows, C, mode, res, 9, seed++);
}

TEST_F(LayerNormTest, AdaInBroadcastsOverTokensOfEachSample) {
  check(16 * 3, 256, NormMode::adain, true, 16, 500);  // 3 clips of 16 frames
  check(5, 256, NormMode::adain, false, 1, 501);        // one token per sample (the mapping network)
}

// One residual row a sample, added to each of its tokens (the generator's cross-attention to its one memory
// token): 3 clips of 7 frames, one clip of 13, and a single token.
TEST_F(LayerNormTest, ResidualRowAddedToEveryTokenOfASample) {
  check(21, 36, NormMode::adain, true, 7, 700, 0.f, 7);
  check(13, 12, NormMode::adain, true, 13, 701, 0.f, 13);
  check(13, 4, NormMode::plain, true, 1, 702, 0.f, 13);
  check(1, 256, NormMode::adain, true, 1, 703, 0.f, 1);
}

TEST_F(LayerNormTest, LargeMeanIsStable) { check(33, 256, NormMode::plain, false, 1, 600, 100.f); }

TEST_F(LayerNormTest, InPlace) {
  const uint32_t rows = 10, C = 64;
  auto x = vmp_test::random_uniform(rows * C, 7);
  vmp_test::DeviceTensor t(x);
  kernels::LayerNorm op(dev());
  kernels::LayerNormArgs a;
  a.rows = rows;
  a.C = C;
  a.x = a.out = t.binding();
  a.mode = NormMode::plain;
  engine::Stream s(dev());
  op.record(s, a);
  s.submit_and_wait();
  std::vector<float> got(rows * C), want(rows * C);
  dev().download(t.buffer(), 0, got.data(), got.size() * 4);
  kernels::layernorm_ref(a, x.data(), nullptr, nullptr, nullptr, want.data());
  EXPECT_TRUE(vmp_test::compare(got, want, {}));
}

TEST_F(LayerNormTest, NanInARowStaysInThatRow) {
  const uint32_t rows = 4, C = 8;
  auto x = vmp_test::random_uniform(rows * C, 8);
  x[2 * C + 5] = std::numeric_limits<float>::quiet_NaN();
  kernels::LayerNorm op(dev());
  kernels::LayerNormArgs a;
  a.rows = rows;
  a.C = C;
  a.mode = NormMode::plain;
  vmp_test::OpCase c{"layernorm nan", {x}, {rows * C}, {}};
  auto r = vmp_test::matches_reference(
      c,
      [&](engine::Stream& s, const auto& ib, const auto& ob) {
        kernels::LayerNormArgs d = a;
        d.x = ib[0];
        d.out = ob[0];
        op.record(s, d);
      },
      [&](const Tensors& ih, Tensors& oh) {
        kernels::layernorm_ref(a, ih[0].data(), nullptr, nullptr, nullptr, oh[0].data());
      });
  EXPECT_TRUE(r);
}

}  // namespace
