// SPDX-License-Identifier: MIT
#include "kernels/copy.h"

#include "engine/error.h"
#include "vmp_shaders.h"

namespace kernels {

using engine::BindingKind;

Copy::Copy(engine::Device& device)
    : device_(device),
      pipeline_(device.pipeline(engine::PipelineDesc{&shaders::copy,
                                                     {BindingKind::texel_rgba32f, BindingKind::storage},
                                                     sizeof(Push),
                                                     {kLocalSize, 1, 1},
                                                     {}})) {}

void Copy::record(engine::Stream& s, const engine::Binding& src, const engine::Binding& dst, uint32_t n) const {
  const uint64_t bytes = uint64_t(n) * 4;
  if (src.range < bytes || dst.range < bytes)
    VMP_FAIL("copy: a binding is smaller than n = " + std::to_string(n) + " floats");
  s.dispatch(pipeline_, {src, dst}, Push{n}, engine::grid_1d(device_, n, kLocalSize * kPerInvocation));
}

}  // namespace kernels
