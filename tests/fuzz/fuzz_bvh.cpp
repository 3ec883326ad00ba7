// SPDX-License-Identifier: MIT
// libFuzzer target: BVH motion files (vmp/bvh.h), then forward kinematics of the first and last frame.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "engine/error.h"
#include "vmp/bvh.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    const vmp::BvhMotion m = vmp::parse_bvh(in, "fuzz.bvh");
    if (!m.frames.empty()) {
      m.world_positions(0);
      m.world_positions(m.frames.size() - 1);
    }
  } catch (const engine::Error&) {
  }
  return 0;
}
