// SPDX-License-Identifier: MIT
#include "bench/timing.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

namespace bench {

Stats Stats::of(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  s.median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  s.min = v.front();
  s.max = v.back();
  return s;
}

Timing time_recorded(engine::Stream& s, bool has_timestamps, int repeat) {
  s.submit_and_wait();  // warm-up: first-touch of memory, caches, any lazy driver work
  std::vector<double> gpu, wall;
  for (int i = 0; i < std::max(1, repeat); ++i) {
    auto t0 = std::chrono::steady_clock::now();
    s.submit_and_wait();
    auto t1 = std::chrono::steady_clock::now();
    wall.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    if (has_timestamps) gpu.push_back(s.elapsed_ms(0, 1));
  }
  Timing t;
  t.wall_ms = Stats::of(wall);
  t.has_gpu = has_timestamps;
  if (has_timestamps) t.gpu_ms = Stats::of(gpu);
  return t;
}

std::string format_ms(const Stats& s) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.3f ms [%.3f..%.3f]", s.median, s.min, s.max);
  return buf;
}

}  // namespace bench
