// SPDX-License-Identifier: MIT
#include "engine/driver_knobs.h"

#include <cstdlib>
#include <mutex>

namespace engine {

namespace {
constexpr const char* kVariable = "LP_NATIVE_VECTOR_WIDTH";
}

VectorWidthChoice choose_lavapipe_vector_width(const char* user_value, bool host_has_avx512) {
  VectorWidthChoice c;
  if (user_value) {
    c.value = user_value;
    c.why = std::string(kVariable) + "=" + c.value + " as set in the environment";
  } else if (host_has_avx512) {
    c.value = "512", c.set_by_vmp = true;
    c.why = std::string(kVariable) + "=512 set by vmp (AVX-512 host: 16-lane subgroups, faster kernels; set " +
            kVariable + "=256 for Mesa's default)";
  } else {
    c.why = std::string(kVariable) + " unset: Mesa's default width (the host has no AVX-512)";
  }
  return c;
}

bool host_has_avx512() {
#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
  return __builtin_cpu_supports("avx512f");
#else
  return false;
#endif
}

const VectorWidthChoice& apply_lavapipe_vector_width() {
  static VectorWidthChoice choice;
  static std::once_flag once;
  std::call_once(once, [] {
    choice = choose_lavapipe_vector_width(std::getenv(kVariable), host_has_avx512());
    if (choice.set_by_vmp) setenv(kVariable, choice.value.c_str(), 0);
  });
  return choice;
}

}  // namespace engine
