// SPDX-License-Identifier: MIT
// Crops of video frames as the BlazePose models take them (MediaPipe's ImageToTensor): an affine
// map per crop from output pixels to frame pixels (a rotated square region, or the whole frame
// letterboxed), bilinear sampling, the border replicated or zero, bytes scaled to [0, 1] or [-1, 1].
// Frames are uint8 BGR (OpenCV's order), packed four bytes to a 32-bit word.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "engine/device.h"
#include "engine/stream.h"

namespace kernels {

struct CropImagePush {  // mirrors `Push` in shaders/crop_image.comp
  uint32_t N, S, width, height, words_per_frame, frames, replicate;
  float scale, offset;
};

// Per crop: m0..m5 of x = m0 u + m1 v + m2, y = m3 u + m4 v + m5, and the frame it reads.
struct CropAffine {
  std::array<float, 6> m{};
  uint32_t frame = 0;
};
// The affines as the kernel reads them: [N, 8] floats (m0..m5, frame, 0).
std::vector<float> pack_affines(const std::vector<CropAffine>& crops);
// Words per frame of width x height BGR bytes.
inline uint32_t frame_words(uint32_t width, uint32_t height) { return (width * height * 3 + 3) / 4; }

struct CropOptions {
  uint32_t size = 256;
  bool replicate = true;  // else zero
  float scale = 1.f, offset = 0.f;  // byte / 255 * scale + offset
};

class CropImage {
 public:
  explicit CropImage(engine::Device& device);
  // frames [frames, words], affines [N, 8], out [N, S, S, 4].
  void record(engine::Stream& s, const engine::Binding& frames, const engine::Binding& affines, const engine::Binding& out,
              uint32_t crops, uint32_t frame_count, uint32_t width, uint32_t height, const CropOptions& o) const;

 private:
  engine::Device& device_;
  const engine::Pipeline& pipeline_;
};

// Reference in double on BGR bytes (frames back to back), out [N, S, S, 4].
void crop_image_ref(const uint8_t* bgr, uint32_t width, uint32_t height, const std::vector<CropAffine>& crops,
                    const CropOptions& o, float* out);

}  // namespace kernels
