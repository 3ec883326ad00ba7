// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "engine/error.h"
#include "kernels/activation.h"
#include "kernels/sequence.h"
#include "tests/kernel_check.h"

namespace {

using vmp_test::Tensors;
class SequenceOpsTest : public vmp_test::DeviceTest {};

TEST_F(SequenceOpsTest, ActivationsMatchReference) {
  kernels::ActivationOp op(dev());
  uint32_t seed = 1;
  for (auto act : {kernels::Activation::gelu, kernels::Activation::relu, kernels::Activation::leaky_gain,
                   kernels::Activation::relu6, kernels::Activation::sigmoid})
    for (uint32_t n : {1u, 7u, 1001u, 65536u * 4u + 3u}) {
      kernels::Epilogue e;
      e.act = act;
      e.slope = 0.2f;
      e.gain = act == kernels::Activation::leaky_gain ? std::sqrt(2.f) : 1.f;
      auto x = vmp_test::random_uniform(n, seed++, -8.f, 8.f);  // past relu6's 6
      if (n > 3) x[2] = std::numeric_limits<float>::quiet_NaN();
      vmp_test::OpCase c{"activation " + std::to_string(int(act)) + " n=" + std::to_string(n), {x}, {n}, {}};
      auto r = vmp_test::matches_reference(
          c, [&](engine::Stream& s, const auto& in, const auto& out) { op.record(s, in[0], out[0], n, e); },
          [&](const Tensors& in, Tensors& out) { kernels::activation_ref(in[0].data(), out[0].data(), n, e); });
      EXPECT_TRUE(r);
    }
}

TEST(PositionalEncoding, MatchesActorFormula) {
  const uint32_t C = 256;
  auto pe = kernels::positional_encoding_table(5, C);
  for (uint32_t i = 0; i < C; ++i) EXPECT_EQ(pe[i], i % 2 ? 1.f : 0.f) << "position 0 is sin 0 / cos 0";
  EXPECT_FLOAT_EQ(pe[C + 0], std::sin(1.f));
  EXPECT_FLOAT_EQ(pe[C + 1], std::cos(1.f));
  const double angle = 3 * std::exp(-10.0 * std::log(10000.0) / C);  // p = 3, 2i = 10
  EXPECT_FLOAT_EQ(pe[3 * C + 10], static_cast<float>(std::sin(angle)));
  EXPECT_FLOAT_EQ(pe[3 * C + 11], static_cast<float>(std::cos(angle)));
}

TEST_F(SequenceOpsTest, AddPositionalEncodingToEverySample) {
  kernels::AddBroadcast op(dev());
  for (uint32_t B : {1u, 3u})
    for (uint32_t T : {1u, 18u, 67u}) {
      const uint32_t C = 256, n = B * T * C, offset = 2 * C;  // table rows from position 2 on
      auto x = vmp_test::random_uniform(n, B * 100 + T);
      auto pe = kernels::positional_encoding_table(T + 2, C);
      vmp_test::OpCase c{"pe add B=" + std::to_string(B) + " T=" + std::to_string(T), {x, pe}, {n}, {}};
      auto r = vmp_test::matches_reference(
          c, [&](engine::Stream& s, const auto& in, const auto& out) { op.record(s, in[0], in[1], out[0], n, T * C, offset); },
          [&](const Tensors& in, Tensors& out) {
            kernels::add_broadcast_ref(in[0].data(), in[1].data(), out[0].data(), n, T * C, offset);
          });
      EXPECT_TRUE(r);
    }
}

TEST_F(SequenceOpsTest, ReparameterizeFromEncoderTokens) {
  kernels::Reparameterize op(dev());
  for (uint32_t B : {1u, 3u, 17u})
    for (uint32_t C : {4u, 256u}) {
      // Encoder output [B, T+2, C]: mu is token 0, logvar token 1 of each sample.
      const uint32_t T2 = 18;
      kernels::ReparameterizePush p{B, C, 0, T2 * C, C, T2 * C};
      auto enc = vmp_test::random_uniform(size_t(B) * T2 * C, B + C, -2.f, 2.f);
      auto eps = vmp_test::random_uniform(size_t(B) * C, B + C + 1, -3.f, 3.f);
      vmp_test::OpCase c{"reparameterize B=" + std::to_string(B) + " C=" + std::to_string(C), {enc, eps}, {size_t(B) * C}, {}};
      auto r = vmp_test::matches_reference(
          c, [&](engine::Stream& s, const auto& in, const auto& out) { op.record(s, in[0], in[0], in[1], out[0], p); },
          [&](const Tensors& in, Tensors& out) {
            kernels::reparameterize_ref(in[0].data(), in[0].data(), in[1].data(), out[0].data(), p);
          });
      EXPECT_TRUE(r);
    }
}

TEST_F(SequenceOpsTest, MaskedMeanOverValidFrames) {
  kernels::MaskedMean op(dev());
  const uint32_t B = 4, T = 7, C = 12, ld = 16;
  kernels::MaskedMeanPush p{B, T, C, T * ld, ld};
  auto x = vmp_test::random_uniform(size_t(B) * T * ld, 3);
  // Sample 0: all valid; 1: first 3; 2: only the last; 3: none (NaN, as 0 / 0).
  std::vector<float> mask(B * T, 0.f);
  for (uint32_t t = 0; t < T; ++t) {
    mask[0 * T + t] = 1.f;
    mask[1 * T + t] = t < 3 ? 1.f : 0.f;
    mask[2 * T + t] = t == T - 1 ? 1.f : 0.f;
  }
  vmp_test::OpCase c{"masked mean", {x, mask}, {B * C}, {}};
  auto r = vmp_test::matches_reference(
      c, [&](engine::Stream& s, const auto& in, const auto& out) { op.record(s, in[0], in[1], out[0], p); },
      [&](const Tensors& in, Tensors& out) { kernels::masked_mean_ref(in[0].data(), in[1].data(), out[0].data(), p); });
  EXPECT_TRUE(r);
}

TEST_F(SequenceOpsTest, ConcatTokensBeforeFramesAndTranspose) {
  kernels::CopyRows op(dev());
  const uint32_t B = 3, T = 5, C = 8, T2 = T + 2;
  auto tokens = vmp_test::random_uniform(2 * C, 1);  // learned mu and sigma tokens, shared by samples
  auto frames = vmp_test::random_uniform(B * T * C, 2);
  // seq [B, T+2, C] = cat(tokens broadcast over B, frames)
  kernels::CopyRowsPush put_tokens{B, 2, C, 0, 0, C, 0, T2 * C, C};
  kernels::CopyRowsPush put_frames{B, T, C, 0, T * C, C, 2 * C, T2 * C, C};
  vmp_test::OpCase c{"concat", {tokens, frames}, {B * T2 * C}, {0, 0, 0}};
  auto r = vmp_test::matches_reference(
      c,
      [&](engine::Stream& s, const auto& in, const auto& out) {
        op.record(s, in[0], out[0], put_tokens);
        op.record(s, in[1], out[0], put_frames);
      },
      [&](const Tensors& in, Tensors& out) {
        kernels::copy_rows_ref(in[0].data(), out[0].data(), put_tokens);
        kernels::copy_rows_ref(in[1].data(), out[0].data(), put_frames);
      });
  EXPECT_TRUE(r);

  // [B, T, C] -> [T, B, C]
  kernels::CopyRowsPush transpose{B, T, C, 0, T * C, C, 0, C, B * C};
  vmp_test::OpCase t{"transpose", {frames}, {B * T * C}, {0, 0, 0}};
  auto r2 = vmp_test::matches_reference(
      t, [&](engine::Stream& s, const auto& in, const auto& out) { op.record(s, in[0], out[0], transpose); },
      [&](const Tensors& in, Tensors& out) {
        for (uint32_t b = 0; b < B; ++b)
          for (uint32_t tt = 0; tt < T; ++tt)
            for (uint32_t ch = 0; ch < C; ++ch) out[0][(tt * B + b) * C + ch] = in[0][(b * T + tt) * C + ch];
      });
  EXPECT_TRUE(r2);
}

TEST_F(SequenceOpsTest, MisalignedStridesAreRejected) {
  kernels::CopyRows op(dev());
  vmp_test::DeviceTensor a(vmp_test::random_uniform(64, 1));
  engine::Stream s(dev());
  EXPECT_THROW(op.record(s, a.binding(), a.binding(), kernels::CopyRowsPush{1, 1, 6, 0, 0, 0, 0, 0, 0}), engine::Error);
}

}  // namespace
