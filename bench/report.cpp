// SPDX-License-Identifier: MIT
#include <cmath>
#include <cstdio>
#include <random>

#include "bench/entries.h"

namespace bench {

void print_row(const Row& r, const Ceilings& c) {
  if (!r.ok) {
    std::printf("  %-40s FAILED: %s\n", r.name.c_str(), r.note.c_str());
    return;
  }
  const double ms = r.timing.best_estimate_ms();
  if (r.memory_bound) {
    const double gbps = r.work / (ms * 1e6);
    std::printf("  %-40s %9.3f ms %9.2f GB/s     %5.2fx shader copy (%.2f GB/s)\n", r.name.c_str(), ms, gbps,
                gbps / c.shader_copy_gbps, c.shader_copy_gbps);
  } else {
    const double gf = r.work / (ms * 1e6);
    std::printf("  %-40s %9.3f ms %9.2f GFLOP/s  %5.2fx arithmetic (%.1f GFLOP/s)\n", r.name.c_str(), ms, gf,
                gf / c.gflops, c.gflops);
  }
  std::printf("  %-40s   gpu %s | wall %s\n", "", r.timing.has_gpu ? format_ms(r.timing.gpu_ms).c_str() : "n/a",
              format_ms(r.timing.wall_ms).c_str());
}

std::vector<float> random_floats(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> dist(-1.f, 1.f);
  std::vector<float> v(n);
  for (float& x : v) x = dist(rng);
  return v;
}

bool matches(const std::vector<float>& got, const std::vector<float>& want, float tol, std::string& why) {
  for (size_t i = 0; i < got.size(); ++i)
    if (!(std::fabs(got[i] - want[i]) <= tol * (1.f + std::fabs(want[i])))) {
      why = "element " + std::to_string(i) + " is " + std::to_string(got[i]) + ", expected " + std::to_string(want[i]);
      return false;
    }
  return true;
}

}  // namespace bench
