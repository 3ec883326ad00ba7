// SPDX-License-Identifier: MIT
#include "kernels/activation.h"

#include "kernels/launch.h"
#include "vmp_shaders.h"

namespace kernels {

using engine::BindingKind;

ActivationOp::ActivationOp(engine::Device& device)
    : device_(device),
      pipeline_(elementwise_pipeline(device, shaders::activation, {BindingKind::texel_rgba32f, BindingKind::storage},
                                     sizeof(ActivationPush))) {}

void ActivationOp::record(engine::Stream& s, const engine::Binding& x, const engine::Binding& out, uint32_t n,
                          const Epilogue& act) const {
  require_floats("activation", "x", x, n);
  require_floats("activation", "out", out, n);
  s.dispatch(pipeline_, {x, out}, ActivationPush{n, static_cast<uint32_t>(act.act), act.slope, act.gain},
             engine::grid_1d(device_, n, kLocalSize * 4));
}

}  // namespace kernels
