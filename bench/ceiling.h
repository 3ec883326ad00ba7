// SPDX-License-Identifier: MIT
// The device's own ceilings, measured in the same run as every other figure: arithmetic (independent
// multiply-add chains) and memory (a shader copy, and the transfer engine's vkCmdCopyBuffer).
#pragma once
#include <string>

#include "bench/timing.h"
#include "engine/device.h"

namespace bench {

struct Ceilings {
  double gflops = 0;           // fp32 multiply-add chains
  double shader_copy_gbps = 0; // texel-load / vec4-store copy shader, read + write bytes
  double transfer_copy_gbps = 0;
  Timing fma, shader_copy, transfer_copy;
  bool verified = false;       // every ceiling kernel's output matched its CPU reference
  std::string failure;
};

// tiny: smaller buffers and shorter runs (CI); the figures are then rougher.
Ceilings measure_ceilings(engine::Device& device, int repeat, bool tiny = false);

}  // namespace bench
