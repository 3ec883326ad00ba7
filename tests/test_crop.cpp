// SPDX-License-Identifier: MIT
// The frame-crop kernel against its CPU reference: rotated regions that leave the frame (border
// replicated) and a letterbox (border zero, [-1, 1]), several crops of two frames in one dispatch,
// frame sizes whose byte count is not a multiple of 4, one-pixel crops.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "kernels/crop.h"
#include "tests/kernel_check.h"

namespace {

class CropTest : public vmp_test::DeviceTest {};

TEST_F(CropTest, MatchesTheReference) {
  struct Case {
    uint32_t width, height, size;
    bool replicate;
    float scale, offset;
  };
  for (const Case& c : {Case{37, 23, 16, true, 1.f, 0.f}, Case{64, 48, 29, false, 2.f, -1.f}, Case{5, 3, 1, true, 1.f, 0.f}}) {
    std::mt19937 rng(c.width);
    const uint32_t frames = 2;
    std::vector<uint8_t> bgr(size_t(c.width) * c.height * 3 * frames);
    for (uint8_t& b : bgr) b = uint8_t(rng() & 0xff);
    // Words per frame: each frame's bytes start on a word (the kernel's layout).
    const uint32_t words = kernels::frame_words(c.width, c.height);
    std::vector<float> packed(size_t(words) * frames, 0.f);
    for (uint32_t f = 0; f < frames; ++f)
      std::memcpy(reinterpret_cast<uint8_t*>(packed.data()) + size_t(f) * words * 4, bgr.data() + size_t(f) * c.width * c.height * 3,
                  size_t(c.width) * c.height * 3);
    std::vector<kernels::CropAffine> crops;
    for (float angle : {0.f, 0.7f, -2.1f}) {
      const float side = 0.9f * float(std::max(c.width, c.height)) / float(c.size);  // reaches past the frame
      kernels::CropAffine a;
      a.m = {side * std::cos(angle), -side * std::sin(angle), c.width * 0.4f, side * std::sin(angle), side * std::cos(angle),
             c.height * 0.3f};
      a.frame = uint32_t(crops.size() % frames);
      crops.push_back(a);
    }
    kernels::CropOptions o;
    o.size = c.size, o.replicate = c.replicate, o.scale = c.scale, o.offset = c.offset;
    vmp_test::OpCase oc{"crop " + std::to_string(c.width) + "x" + std::to_string(c.height) + " -> " + std::to_string(c.size) +
                            (c.replicate ? " replicate" : " zero"),
                        {packed, kernels::pack_affines(crops)},
                        {crops.size() * c.size * c.size * 4},
                        {}};
    kernels::CropImage op(dev());
    EXPECT_TRUE(vmp_test::matches_reference(
        oc,
        [&](engine::Stream& st, const auto& in, const auto& out) {
          op.record(st, in[0], in[1], out[0], uint32_t(crops.size()), frames, c.width, c.height, o);
        },
        [&](const vmp_test::Tensors&, vmp_test::Tensors& out) {
          // The reference reads the frames back to back; the kernel's layout rounds each to a word.
          std::vector<uint8_t> spaced(size_t(words) * 4 * frames);
          std::memcpy(spaced.data(), packed.data(), spaced.size());
          std::vector<uint8_t> dense;
          for (uint32_t f = 0; f < frames; ++f)
            dense.insert(dense.end(), spaced.begin() + long(size_t(f) * words * 4),
                         spaced.begin() + long(size_t(f) * words * 4 + size_t(c.width) * c.height * 3));
          kernels::crop_image_ref(dense.data(), c.width, c.height, crops, o, out[0].data());
        }));
  }
}

}  // namespace
