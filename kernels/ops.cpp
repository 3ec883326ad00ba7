// SPDX-License-Identifier: MIT
#include "kernels/ops.h"

namespace kernels {

const engine::OpRegistry& all_ops() {
  static const engine::OpRegistry registry = [] {
    engine::OpRegistry r;
    register_ops(r);
    return r;
  }();
  return registry;
}

}  // namespace kernels
