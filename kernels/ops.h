// SPDX-License-Identifier: MIT
// The kernels as graph ops. The engine knows no op by name: register_ops() tells it every op the
// kernel units define. Each op is documented where it is implemented, beside its launcher
// (kernels/<unit>.cpp, "The graph ops on these launchers"), and declares its attribute keys there;
// kernels/CMakeLists.txt's vmp_kernel() calls say which units register ops.
#pragma once
#include "engine/op.h"

namespace kernels {

// Adds every unit's ops (register_<unit>_ops, generated from kernels/CMakeLists.txt).
void register_ops(engine::OpRegistry& registry);
// A registry holding every op, made once (what most programs pass to an Executor).
const engine::OpRegistry& all_ops();

}  // namespace kernels
