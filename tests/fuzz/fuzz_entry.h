// SPDX-License-Identifier: MIT
// What every fuzz target shares: its entry point returns what became of the input, so that the same
// function serves libFuzzer (which only needs it not to crash) and the regression replay
// (tests/test_fuzz_regressions.cpp, which checks each kept input still ends as it did when kept).
#pragma once
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

#include "engine/error.h"

namespace vmp_fuzz {

// "parsed" when `step` returns, "rejected: <message>" when it throws engine::Error.
inline std::string outcome(const std::function<void()>& step) {
  try {
    step();
  } catch (const engine::Error& e) {
    return std::string("rejected: ") + e.what();
  }
  return "parsed";
}

}  // namespace vmp_fuzz

// Each target defines `std::string vmp_fuzz_<target>(const uint8_t*, size_t)`; built as a fuzzer
// (VMP_FUZZ_REPLAY undefined) it also becomes libFuzzer's entry point.
#ifdef VMP_FUZZ_REPLAY
#define VMP_FUZZ_TARGET(target)
#else
#define VMP_FUZZ_TARGET(target)                                                  \
  extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {      \
    (void)vmp_fuzz_##target(data, size);                                         \
    return 0;                                                                    \
  }
#endif
