// SPDX-License-Identifier: MIT
#include "kernels/scaled_add.h"

#include "engine/error.h"
#include "vmp_shaders.h"

namespace kernels {

using engine::BindingKind;

ScaledAdd::ScaledAdd(engine::Device& device)
    : device_(device),
      pipeline_(device.pipeline(engine::PipelineDesc{
          &shaders::scaled_add,
          {BindingKind::texel_rgba32f, BindingKind::texel_rgba32f, BindingKind::storage},
          sizeof(Push),
          {kLocalSize, 1, 1},
          {}})) {}

void ScaledAdd::record(engine::Stream& s, const engine::Binding& x, const engine::Binding& y,
                       const engine::Binding& out, uint32_t n, float alpha, float beta) const {
  const uint64_t bytes = uint64_t(n) * 4;
  if (x.range < bytes || y.range < bytes || out.range < bytes)
    VMP_FAIL("scaled_add: a binding is smaller than n = " + std::to_string(n) + " floats");
  s.dispatch(pipeline_, {x, y, out}, Push{n, alpha, beta}, engine::grid_1d(device_, n, kLocalSize * kPerInvocation));
}

}  // namespace kernels
