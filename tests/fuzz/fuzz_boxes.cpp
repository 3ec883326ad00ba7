// SPDX-License-Identifier: MIT
// libFuzzer target: person box files (vmp/box_file.h); the first byte picks the expected frame count.
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/error.h"
#include "vmp/box_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  try {
    vmp::parse_boxes_json(std::string(reinterpret_cast<const char*>(data) + 1, size - 1), "fuzz.json", data[0] % 8);
  } catch (const engine::Error&) {
  }
  return 0;
}
