// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <cstdint>

namespace engine {

// A SPIR-V module compiled from shaders/ at build time and linked into the binary.
struct SpirvBlob {
  const uint32_t* words;
  size_t word_count;
  const char* name;     // the variant's symbol, e.g. "gemm_sg8"
  const char* defines;  // the -D list it was compiled with, for logs and errors
};

}  // namespace engine
