// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cstring>
#include <map>
#include <numeric>
#include <vector>

#include "engine/error.h"
#include "engine/spirv_interface.h"
#include "engine/stream.h"
#include "kernels/copy.h"
#include "kernels/scaled_add.h"
#include "tests/kernel_check.h"
#include "tests/skip.h"
#include "vmp_shaders.h"

namespace {

class BufferTest : public vmp_test::DeviceTest {};

using vmp_test::error_of;

TEST_F(BufferTest, UploadDownloadRoundTripOddSizes) {
  for (size_t bytes : {size_t(1), size_t(3), size_t(7), size_t(4097), size_t(1000003), (size_t(65) << 20) + 5}) {
    std::vector<uint8_t> src(bytes);
    for (size_t i = 0; i < bytes; ++i) src[i] = static_cast<uint8_t>((i * 2654435761u) >> 13);
    engine::Buffer b(dev(), bytes, engine::MemoryKind::device, "round trip");
    dev().upload(b, 0, src.data(), bytes);
    std::vector<uint8_t> back(bytes, 0);
    dev().download(b, 0, back.data(), bytes);
    EXPECT_EQ(std::memcmp(src.data(), back.data(), bytes), 0) << "size " << bytes;
  }
}

TEST_F(BufferTest, PartialRangesAtOffsets) {
  engine::Buffer b(dev(), 1001, engine::MemoryKind::device, "offsets");
  std::vector<uint8_t> zeros(1001, 0), part(37, 0xAB);
  dev().upload(b, 0, zeros.data(), zeros.size());
  dev().upload(b, 501, part.data(), part.size());
  std::vector<uint8_t> back(1001);
  dev().download(b, 0, back.data(), back.size());
  for (size_t i = 0; i < back.size(); ++i) ASSERT_EQ(back[i], (i >= 501 && i < 538) ? 0xAB : 0) << i;
  EXPECT_NE(error_of([&] { dev().upload(b, 1000, part.data(), part.size()); }).find("overruns"), std::string::npos);
}

TEST_F(BufferTest, BindingLargerThanMaxStorageBufferRangeIsRefused) {
  const uint64_t limit = dev().caps().max_storage_buffer_range;
  if (limit >= (uint64_t(1) << 31)) VMP_SKIP("device", "the device's storage range limit is too large to exceed here");
  engine::Buffer big(dev(), limit + 256, engine::MemoryKind::device, "too big");
  engine::Buffer small(dev(), 256, engine::MemoryKind::device, "small");
  kernels::Copy copy(dev());
  engine::Stream s(dev());
  // The texel source may be larger than the storage limit; the storage destination may not.
  const std::string err = error_of([&] { copy.record(s, small.all(), big.all(), 64); });
  EXPECT_NE(err.find("maxStorageBufferRange"), std::string::npos) << err;
  EXPECT_NE(err.find("too big"), std::string::npos) << "names the buffer: " << err;
}

TEST_F(BufferTest, DispatchHelperChecksBindingsPushAndGroups) {
  kernels::Copy copy(dev());
  engine::Buffer a(dev(), 1024, engine::MemoryKind::device, "a");
  const engine::Pipeline& p = dev().pipeline(engine::PipelineDesc{
      &shaders::copy, {engine::BindingKind::texel_rgba32f, engine::BindingKind::storage}, 4, {64, 1, 1}, {}});
  engine::Stream s(dev());
  uint32_t n = 16;
  EXPECT_NE(error_of([&] { s.dispatch(p, {a.all()}, n, {1, 1, 1}); }).find("takes 2 bindings"), std::string::npos);
  uint64_t wrong_push = 16;
  EXPECT_NE(error_of([&] { s.dispatch(p, {a.all(), a.all()}, wrong_push, {1, 1, 1}); }).find("bytes of push"),
            std::string::npos);
  EXPECT_NE(error_of([&] { s.dispatch(p, {a.all(), a.range(512, 1024)}, n, {1, 1, 1}); }).find("overruns"),
            std::string::npos);
  EXPECT_NE(error_of([&] { s.dispatch(p, {a.all(), a.range(4, 64)}, n, {1, 1, 1}); }).find("OffsetAlignment"),
            std::string::npos);
  const uint32_t too_many = dev().caps().max_group_count[0] + 1u;
  if (too_many != 0) {
    EXPECT_NE(error_of([&] { s.dispatch(p, {a.all(), a.all()}, n, {too_many, 1, 1}); }).find("maxComputeWorkGroupCount"),
              std::string::npos);
  }
}

// Pipeline descriptions are checked against the interface the SPIR-V declares.
TEST(SpirvInterface, ReadsBindingsAndPushSize) {
  using engine::ShaderBinding;
  const engine::SpirvInterface add = engine::read_spirv_interface(shaders::scaled_add);
  EXPECT_EQ(add.bindings, (std::map<uint32_t, ShaderBinding>{{0, ShaderBinding::uniform_texel_buffer},
                                                             {1, ShaderBinding::uniform_texel_buffer},
                                                             {2, ShaderBinding::storage_buffer}}));
  EXPECT_EQ(add.push_bytes, 16u);  // uint n; float alpha, beta; uint act
  EXPECT_EQ(engine::read_spirv_interface(shaders::gemm_simple).push_bytes, 4u * 26);  // kernels::GemmPush: 26 fields of 4 bytes
  const uint32_t not_spirv[6] = {1, 2, 3, 4, 5, 6};
  EXPECT_NE(error_of([&] { engine::read_spirv_interface(engine::SpirvBlob{not_spirv, 6, "junk", ""}); })
                .find("junk: not a SPIR-V module"),
            std::string::npos);
}

TEST_F(BufferTest, PipelinesThatDisagreeWithTheirShaderAreRefused) {
  using K = engine::BindingKind;
  auto refused = [&](std::vector<K> bindings, uint32_t push) {
    return error_of([&] { dev().pipeline(engine::PipelineDesc{&shaders::scaled_add, bindings, push, {64, 1, 1}, {}}); });
  };
  EXPECT_EQ(refused({K::texel_rgba32f, K::texel_rgba32f, K::storage}, 16), "");  // kernels::ScaledAdd::Push: n, alpha, beta, act
  EXPECT_EQ(refused({K::texel_rgba32f, K::texel_rgba32f, K::storage}, 12),
            "pipeline scaled_add: the shader's push constants hold 16 bytes, its description 12");
  EXPECT_EQ(refused({K::texel_rgba32f, K::texel_rgba32f}, 16),
            "pipeline scaled_add: the shader declares binding 2, the description has 2");
  EXPECT_EQ(refused({K::texel_rgba32f, K::texel_rgba32f, K::storage, K::storage}, 16),
            "pipeline scaled_add: binding 3 is described but the shader declares none");
  EXPECT_EQ(refused({K::texel_rgba32f, K::storage, K::storage}, 16),
            "pipeline scaled_add: binding 1 is a uniform texel buffer in the shader, a storage buffer in its description");
}

TEST_F(BufferTest, GridFoldsPastTheGroupCountLimit) {
  const uint32_t max_x = dev().caps().max_group_count[0];
  engine::Groups g = engine::grid_1d(dev(), uint64_t(max_x) * 64, 64);
  EXPECT_EQ(g.x, max_x);
  EXPECT_EQ(g.y, 1u);
  g = engine::grid_1d(dev(), (uint64_t(max_x) + 1) * 64, 64);
  EXPECT_EQ(g.y, 2u);
  EXPECT_LE(g.x, max_x);
  EXPECT_GE(uint64_t(g.x) * g.y, uint64_t(max_x) + 1);
  g = engine::grid_1d(dev(), 0, 64);
  EXPECT_EQ(g.x, 0u);
}

TEST_F(BufferTest, TimestampsMeasureWork) {
  if (!dev().caps().timestamps) VMP_SKIP("device", "the device has no timestamps");
  const uint32_t n = 1 << 20;
  vmp_test::DeviceTensor x(vmp_test::random_uniform(n, 3));
  vmp_test::GuardedOutput out(n);
  kernels::Copy copy(dev());
  engine::Stream s(dev(), 4);
  uint32_t t0 = s.timestamp();
  copy.record(s, x.binding(), out.binding(), n);
  uint32_t t1 = s.timestamp();
  s.submit_and_wait();
  const double ms = s.elapsed_ms(t0, t1);
  EXPECT_GT(ms, 0.0);
  EXPECT_LT(ms, 10000.0);
  s.submit_and_wait();  // a recording can be re-run
  EXPECT_GT(s.elapsed_ms(t0, t1), 0.0);
}

}  // namespace
