// SPDX-License-Identifier: MIT
#include "kernels/rotation.h"

#include "kernels/launch.h"
#include "vmp_shaders.h"

namespace kernels {

RotationToMatrix::RotationToMatrix(engine::Device& d)
    : device_(d),
      pipeline_(elementwise_pipeline(d, shaders::rotation, {engine::BindingKind::storage, engine::BindingKind::storage},
                                     sizeof(RotationPush))) {}

void RotationToMatrix::record(engine::Stream& s, RotationInput kind, const engine::Binding& in,
                              const engine::Binding& out, uint32_t n, uint32_t in_stride) const {
  const uint32_t width = kind == RotationInput::rot6d ? 6 : 3;
  if (in_stride == 0) in_stride = width;
  if (n == 0 || in_stride < width) VMP_FAIL("rotation: n must be positive and in_stride at least " + std::to_string(width));
  require_floats("rotation", "input", in, uint64_t(n - 1) * in_stride + width);
  require_floats("rotation", "output", out, uint64_t(n) * 9);
  s.dispatch(pipeline_, {in, out}, RotationPush{n, static_cast<uint32_t>(kind), in_stride},
             engine::grid_1d(device_, n, kLocalSize));
}

}  // namespace kernels
