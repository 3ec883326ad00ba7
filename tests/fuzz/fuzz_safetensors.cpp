// SPDX-License-Identifier: MIT
// libFuzzer target for the safetensors header parser. Build with clang and -DVMP_FUZZ=ON, then e.g.
//   ./build-fuzz/tests/fuzz_safetensors -max_total_time=60
// Any input may be rejected with engine::Error; a crash, hang or sanitizer report is a bug.
#include <vector>

#include "engine/safetensors.h"
#include "tests/fuzz/fuzz_entry.h"

std::string vmp_fuzz_safetensors(const uint8_t* data, size_t size) {
  return vmp_fuzz::outcome([&] {
    auto f = engine::SafetensorsFile::from_bytes(std::vector<uint8_t>(data, data + size), "fuzz");
    for (const auto& t : f.tensors())
      if (t.dtype == engine::DType::f32 || t.dtype == engine::DType::f16 || t.dtype == engine::DType::bf16)
        f.read_f32(t.name);
  });
}
VMP_FUZZ_TARGET(safetensors)
