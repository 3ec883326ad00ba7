// SPDX-License-Identifier: MIT
// libFuzzer target for the safetensors header parser. Build with clang and -DVMP_FUZZ=ON, then e.g.
//   ./build-fuzz/tests/fuzz_safetensors -max_total_time=60
// Any input may be rejected with engine::Error; a crash, hang or sanitizer report is a bug.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/error.h"
#include "engine/safetensors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    auto f = engine::SafetensorsFile::from_bytes(std::vector<uint8_t>(data, data + size), "fuzz");
    for (const auto& t : f.tensors())
      if (t.dtype == engine::DType::f32 || t.dtype == engine::DType::f16 || t.dtype == engine::DType::bf16)
        f.read_f32(t.name);
  } catch (const engine::Error&) {
  }
  return 0;
}
