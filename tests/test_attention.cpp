// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "kernels/attention.h"
#include "kernels/shader_tiles.h"
#include "kernels/softmax.h"
#include "tests/kernel_check.h"

namespace {

using vmp_test::Tensors;

class SoftmaxTest : public vmp_test::DeviceTest {};

void check_softmax(uint32_t rows, uint32_t L, float magnitude, int mask_mode, uint32_t seed) {
  // mask_mode 0: none; 1: random keys masked; 2: all but one key masked; 3: every key masked
  const uint32_t ld = kernels::round_up4(L) + 4, ldm = kernels::round_up4(L);
  const uint32_t rows_per_batch = 3, batches = (rows + rows_per_batch - 1) / rows_per_batch;
  auto x = vmp_test::random_uniform(size_t(rows) * ld, seed, -magnitude, magnitude);
  std::vector<float> mask(size_t(batches) * ldm, 0.f);
  for (uint32_t b = 0; b < batches; ++b)
    for (uint32_t j = 0; j < L; ++j) {
      float& m = mask[size_t(b) * ldm + j];
      if (mask_mode == 1) m = ((j * 7 + b * 3) % 5 == 0) ? 1.f : 0.f;
      if (mask_mode == 2) m = j == (b % L) ? 0.f : 1.f;
      if (mask_mode == 3) m = 1.f;
    }
  std::ostringstream name;
  name << "softmax rows=" << rows << " L=" << L << " magnitude=" << magnitude << " mask=" << mask_mode;
  kernels::Softmax op(vmp_test::device());
  vmp_test::OpCase c{name.str(), {x, mask}, {size_t(rows) * ld}, {}};
  auto r = vmp_test::matches_reference(
      c,
      [&](engine::Stream& s, const auto& in, const auto& out) {
        op.record(s, in[0], out[0], rows, L, ld, 0.5f, mask_mode ? &in[1] : nullptr, rows_per_batch, ldm);
      },
      [&](const Tensors& in, Tensors& out) {
        kernels::softmax_ref(in[0].data(), out[0].data(), rows, L, ld, 0.5f, mask_mode ? in[1].data() : nullptr,
                             rows_per_batch, ldm);
      });
  EXPECT_TRUE(r);
}

TEST_F(SoftmaxTest, ShapesMasksAndLargeLogits) {
  uint32_t seed = 1;
  for (uint32_t rows : {1u, 7u, 130u})
    for (uint32_t L : {1u, 3u, 5u, 64u, 148u, 301u})
      for (int mask : {0, 1, 2}) check_softmax(rows, L, 4.f, mask, seed++);
  check_softmax(9, 67, 3000.f, 0, seed++);  // exp would overflow without the max subtraction
  check_softmax(9, 67, 3000.f, 2, seed++);
}

TEST_F(SoftmaxTest, FullyMaskedRowsAreNaNLikePyTorch) { check_softmax(6, 10, 1.f, 3, 99); }

TEST_F(SoftmaxTest, NanAndInfLogitsPoisonTheirRow) {
  const uint32_t rows = 4, L = 9, ld = 12;
  auto x = vmp_test::random_uniform(rows * ld, 5);
  x[1 * ld + 3] = std::numeric_limits<float>::quiet_NaN();
  x[2 * ld + 8] = std::numeric_limits<float>::infinity();
  x[3 * ld + 0] = -std::numeric_limits<float>::infinity();  // just a zero probability
  kernels::Softmax op(dev());
  vmp_test::OpCase c{"softmax nan/inf", {x}, {rows * ld}, {}};
  auto r = vmp_test::matches_reference(
      c, [&](engine::Stream& s, const auto& in, const auto& out) { op.record(s, in[0], out[0], rows, L, ld); },
      [&](const Tensors& in, Tensors& out) {
        kernels::softmax_ref(in[0].data(), out[0].data(), rows, L, ld, 1.f, nullptr, 1, 0);
      });
  EXPECT_TRUE(r);
}

struct AttnCase {
  uint32_t batch, heads, q_len, kv_len, head_dim;
  bool packed;    // self-attention reading q, k, v out of one [B, L, 3C] in_proj output
  int mask_mode;  // as in check_softmax
  float magnitude = 1.f;
};

// The fused one-pass kernel, and the three-dispatch path on either GEMM.
struct AttnPath {
  kernels::Gemm::Variant gemm;
  kernels::Attention::Path path;
  const char* name;
};

class AttentionTest : public vmp_test::DeviceTest, public ::testing::WithParamInterface<AttnPath> {};

void check_attention(const AttnCase& a, const AttnPath& path, uint32_t seed) {
  engine::Device& dev = vmp_test::device();
  const uint32_t C = a.heads * a.head_dim;
  kernels::AttentionArgs args;
  args.batch = a.batch;
  args.heads = a.heads;
  args.q_len = a.q_len;
  args.kv_len = a.kv_len;
  args.head_dim = a.head_dim;
  Tensors in;
  uint32_t q_ld, kv_ld, q_off = 0, k_off = 0, v_off = 0;
  if (a.packed) {
    q_ld = kv_ld = 3 * C;
    k_off = C;
    v_off = 2 * C;
    in.push_back(vmp_test::random_uniform(size_t(a.batch) * a.q_len * 3 * C, seed, -a.magnitude, a.magnitude));
    in.push_back({0.f});
  } else {
    // Cross-attention: queries [B, Lq, C]; keys and values packed [B, Lkv, 2C].
    q_ld = C;
    kv_ld = 2 * C;
    v_off = C;
    in.push_back(vmp_test::random_uniform(size_t(a.batch) * a.q_len * C, seed, -a.magnitude, a.magnitude));
    in.push_back(vmp_test::random_uniform(size_t(a.batch) * a.kv_len * 2 * C, seed + 1, -a.magnitude, a.magnitude));
  }
  const uint32_t mask_ld = kernels::round_up4(a.kv_len);
  std::vector<float> mask(size_t(a.batch) * mask_ld, 0.f);
  for (uint32_t b = 0; b < a.batch; ++b)
    for (uint32_t j = 0; j < a.kv_len; ++j) {
      float& m = mask[size_t(b) * mask_ld + j];
      if (a.mask_mode == 1) m = j >= a.kv_len - b ? 1.f : 0.f;  // padded tail, longer per batch
      if (a.mask_mode == 2) m = j == (b % a.kv_len) ? 0.f : 1.f;
    }
  in.push_back(mask);
  kernels::Gemm gemm(dev, path.gemm);
  kernels::Attention attn(dev, gemm, path.path);
  // Wider heads than the fused kernel's column groups take the unfused path (8-lane devices: 64).
  if (path.path == kernels::Attention::Path::fused &&
      a.head_dim > kernels::tiles::kAttentionColumnGroups * 4 * dev.caps().subgroup_size)
    return;
  EXPECT_EQ(attn.fused(args), path.path == kernels::Attention::Path::fused);
  in.push_back(std::vector<float>(std::max<uint64_t>(attn.scratch_floats(args), 1), 0.f));

  std::ostringstream name;
  name << "attention B=" << a.batch << " H=" << a.heads << " Lq=" << a.q_len << " Lkv=" << a.kv_len
       << " dh=" << a.head_dim << (a.packed ? " self" : " cross") << " mask=" << a.mask_mode << " " << path.name;
  vmp_test::OpCase c{name.str(), in, {size_t(a.batch) * a.q_len * C}, {}};
  // Logits in the thousands carry fp32 rounding of ~1e-7 * |logit| into exp(): the normalized error
  // stays within 1e-5, single elements may not.
  if (a.magnitude > 1.f) c.tol.abs = c.tol.rel = 2e-4;
  auto r = vmp_test::matches_reference(
      c,
      [&](engine::Stream& s, const auto& ib, const auto& ob) {
        kernels::AttentionArgs x = args;
        const engine::Binding& kvb = a.packed ? ib[0] : ib[1];
        x.q = {ib[0], q_off, q_ld};
        x.k = {kvb, k_off, kv_ld};
        x.v = {kvb, v_off, kv_ld};
        x.out = {ob[0], 0, C};
        x.key_padding_mask = a.mask_mode ? &ib[2] : nullptr;
        x.mask_ld = mask_ld;
        if (!attn.fused(x)) x.scores = ib[3];
        attn.record(s, x);
      },
      [&](const Tensors& ih, Tensors& oh) {
        const float* kvd = a.packed ? ih[0].data() : ih[1].data();
        kernels::attention_ref(a.batch, a.heads, a.q_len, a.kv_len, a.head_dim, {ih[0].data(), q_off, q_ld, 0},
                               {kvd, k_off, kv_ld, 0}, {kvd, v_off, kv_ld, 0}, oh[0].data(), 0, C, 0,
                               a.mask_mode ? ih[2].data() : nullptr, mask_ld, 0.f);
      });
  EXPECT_TRUE(r);
}

TEST_P(AttentionTest, SelfAndCrossAttentionWithMasks) {
  const AttnCase cases[] = {
      {1, 1, 1, 1, 4, true, 0},      {2, 4, 18, 18, 64, true, 0},  {2, 4, 18, 18, 64, true, 1},
      {3, 4, 18, 18, 64, true, 2},   {3, 4, 16, 1, 64, false, 0},  {2, 2, 37, 148, 32, false, 1},
      {1, 3, 5, 7, 8, false, 2},     {2, 4, 17, 17, 64, true, 0, 30.f},
      // Several key blocks of the fused kernel (64 keys a block at 16 lanes), the online softmax's
      // rescaling with masked tails, and a second column group of head channels.
      {2, 2, 33, 131, 16, false, 1}, {1, 2, 70, 70, 128, true, 2}, {2, 1, 3, 200, 100, false, 1, 8.f},
      // The variants of 2 keys and 2 head channels a lane (at most 2 x subgroup size keys, head
      // channels; kernels/attention.cpp): the generator's 32 frames of 32 channels a head, exactly
      // one block and one column group at 16 lanes (2 a lane) and at 8 (4 a lane); keys and channels
      // short of the block's and the group's end; 2 keys a lane with 4 channels, and 4 keys with 2.
      {2, 4, 32, 32, 32, true, 1},   {3, 2, 30, 30, 28, true, 2},  {1, 3, 9, 14, 12, false, 1},
      {2, 2, 21, 26, 44, false, 1},  {1, 2, 35, 35, 20, true, 2},
  };
  uint32_t seed = 10;
  for (const AttnCase& a : cases) check_attention(a, GetParam(), seed += 10);
}

INSTANTIATE_TEST_SUITE_P(
    Paths, AttentionTest,
    ::testing::Values(AttnPath{kernels::Gemm::Variant::subgroup, kernels::Attention::Path::fused, "fused"},
                      AttnPath{kernels::Gemm::Variant::subgroup, kernels::Attention::Path::unfused, "subgroup_gemm"},
                      AttnPath{kernels::Gemm::Variant::simple, kernels::Attention::Path::unfused, "simple_gemm"}),
    [](const auto& p) { return std::string(p.param.name); });

}  // namespace
