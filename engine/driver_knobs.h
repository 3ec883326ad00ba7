// SPDX-License-Identifier: MIT
// Driver settings vmp chooses for the user when they have not: today one, lavapipe's vector width.
//
// On hosts with AVX-512, lavapipe (Mesa's Vulkan on the CPU) still compiles shaders for 256-bit
// vectors (8-lane subgroups) unless LP_NATIVE_VECTOR_WIDTH=512 is in the environment when the
// driver loads. At 512 the subgroup has 16 lanes and every kernel of vmp runs faster (vmp_bench
// --vector-widths measures both in one run; docs/PERFORMANCE.md), so vmp sets it, once per process,
// before it creates its first Vulkan instance. A value the user set, any value, is kept: 256 is
// Mesa's own default. GPU drivers ignore the variable. An application that loaded lavapipe itself
// before vmp did has fixed the width already; the device name says which it got ("..., 512 bits)").
#pragma once
#include <string>

namespace engine {

struct VectorWidthChoice {
  std::string value;        // what LP_NATIVE_VECTOR_WIDTH holds after the choice ("" if unset)
  bool set_by_vmp = false;  // vmp put it there
  std::string why;          // one line for the log
};

// The decision alone: `user_value` is the variable as found (null: unset).
VectorWidthChoice choose_lavapipe_vector_width(const char* user_value, bool host_has_avx512);

// Whether this x86 CPU runs AVX-512F (false elsewhere).
bool host_has_avx512();

// Makes the choice for this process on the first call (setting the variable if so decided) and
// returns it; later calls return the same.
const VectorWidthChoice& apply_lavapipe_vector_width();

}  // namespace engine
