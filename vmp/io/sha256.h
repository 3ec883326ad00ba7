// SPDX-License-Identifier: MIT
// SHA-256 (FIPS 180-4) of a byte string, as lowercase hex: how the TFLite converter records and
// checks which upstream model file it read.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

namespace vmp {

std::string sha256_hex(const uint8_t* data, size_t size);

}  // namespace vmp
