// SPDX-License-Identifier: MIT
// libFuzzer target: BVH motion files (vmp/io/bvh.h), then forward kinematics of the first and last frame.
#include <sstream>

#include "tests/fuzz/fuzz_entry.h"
#include "vmp/io/bvh.h"

std::string vmp_fuzz_bvh(const uint8_t* data, size_t size) {
  return vmp_fuzz::outcome([&] {
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    const vmp::BvhMotion m = vmp::parse_bvh(in, "fuzz.bvh");
    if (!m.frames.empty()) {
      m.world_positions(0);
      m.world_positions(m.frames.size() - 1);
    }
  });
}
VMP_FUZZ_TARGET(bvh)
