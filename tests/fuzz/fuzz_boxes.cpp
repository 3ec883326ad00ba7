// SPDX-License-Identifier: MIT
// libFuzzer target: person box files (vmp/io/box_file.h); the first byte picks the expected frame count.
#include "tests/fuzz/fuzz_entry.h"
#include "vmp/io/box_file.h"

std::string vmp_fuzz_boxes(const uint8_t* data, size_t size) {
  if (size == 0) return "empty";
  return vmp_fuzz::outcome([&] {
    vmp::parse_boxes_json(std::string(reinterpret_cast<const char*>(data) + 1, size - 1), "fuzz.json", data[0] % 8);
  });
}
VMP_FUZZ_TARGET(boxes)
