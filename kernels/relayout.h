// SPDX-License-Identifier: MIT
// Moves of whole tensors between layouts, as TFLite's person detector needs them: DEPTH_TO_SPACE
// (TensorFlow's channel order) and a RESHAPE whose last axis changes (its rows are padded to 4
// floats, so the bytes move; reshapes that keep the padded layout are graph aliases instead).
#pragma once
#include <cstdint>

#include "engine/device.h"
#include "engine/stream.h"

namespace kernels {

struct DepthToSpacePush {  // mirrors `Push` in shaders/depth_to_space.comp
  uint32_t N, H, W, C, b, cq_in, cq_out;
};
struct ReshapePush {  // mirrors `Push` in shaders/reshape.comp
  uint32_t rows_out, cin, cout, cq_in, cq_out;
};

class DepthToSpace {
 public:
  explicit DepthToSpace(engine::Device& device);
  // x [N, H, W, C*b*b] -> out [N, H*b, W*b, C] (both channel axes padded to 4).
  void record(engine::Stream& s, const engine::Binding& x, const engine::Binding& out, uint32_t N, uint32_t H,
              uint32_t W, uint32_t C, uint32_t block) const;

 private:
  engine::Device& device_;
  const engine::Pipeline& pipeline_;
};

class Reshape {
 public:
  explicit Reshape(engine::Device& device);
  // elements dense elements, rows of cin floats (padded to 4) -> rows of cout floats (padded to 4).
  void record(engine::Stream& s, const engine::Binding& x, const engine::Binding& out, uint64_t elements,
              uint32_t cin, uint32_t cout) const;

 private:
  engine::Device& device_;
  const engine::Pipeline& pipeline_;
};

// References on the padded layouts (the outputs' padding zero).
void depth_to_space_ref(const float* x, float* out, uint32_t N, uint32_t H, uint32_t W, uint32_t C, uint32_t block);
void reshape_ref(const float* x, float* out, uint64_t elements, uint32_t cin, uint32_t cout);

}  // namespace kernels
