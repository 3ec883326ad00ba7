// SPDX-License-Identifier: MIT
// Rotations: 6D (pytorch3d/ACTOR convention, docs/MODEL.md §2 A) and axis-angle (smplx's Rodrigues)
// to row-major 3x3 matrices on the device. The host's own conversions, inverses included, are
// vmp/math/rotations.h.
#pragma once
#include <cstdint>

#include "engine/device.h"
#include "engine/stream.h"

namespace kernels {

enum class RotationInput : uint32_t { rot6d = 0, axis_angle = 1 };

struct RotationPush {
  uint32_t n, mode, in_stride;
};

class RotationToMatrix {
 public:
  explicit RotationToMatrix(engine::Device& device);
  // n rotations, consecutive ones in_stride floats apart in `in`; `out` gets 9 floats each.
  void record(engine::Stream& s, RotationInput kind, const engine::Binding& in, const engine::Binding& out, uint32_t n,
              uint32_t in_stride = 0) const;

 private:
  engine::Device& device_;
  const engine::Pipeline& pipeline_;
};

// The kernel's CPU reference, in double, one rotation at a time.
void rot6d_to_matrix(const float* d6, float* R);      // 6 -> 9
void axis_angle_to_matrix(const float* aa, float* R);  // smplx's batch_rodrigues

}  // namespace kernels
