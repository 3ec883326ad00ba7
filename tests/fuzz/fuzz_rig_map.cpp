// SPDX-License-Identifier: MIT
// libFuzzer target: a user's rig map, JSON (vmp/motion/rigs.h's parse_rig_map).
#include "tests/fuzz/fuzz_entry.h"
#include "vmp/motion/rigs.h"

std::string vmp_fuzz_rig_map(const uint8_t* data, size_t size) {
  return vmp_fuzz::outcome([&] { vmp::parse_rig_map(std::string(reinterpret_cast<const char*>(data), size), "fuzz.json"); });
}
VMP_FUZZ_TARGET(rig_map)
