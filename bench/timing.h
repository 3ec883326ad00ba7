// SPDX-License-Identifier: MIT
// Timing for vmp_bench: a recorded stream is run once untimed (warm-up), then `repeat` times, each
// measured both by GPU timestamps around the work and by the wall clock around submit+wait.
#pragma once
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "engine/device.h"
#include "engine/stream.h"

namespace bench {

struct Stats {
  double median = 0, min = 0, max = 0;
  static Stats of(std::vector<double> v);
};

struct Timing {
  Stats gpu_ms, wall_ms;
  bool has_gpu = false;
  // The figure rates are computed from: GPU time when timestamps exist, else wall time.
  double best_estimate_ms() const { return has_gpu ? gpu_ms.median : wall_ms.median; }
  // The fastest run: what ceilings are taken from (a bound is the best the device did, not its median).
  double fastest_ms() const { return has_gpu ? gpu_ms.min : wall_ms.min; }
};

// `record` records the work between the two timestamps the helper writes.
template <class Record>
Timing time_work(engine::Device& device, int repeat, Record&& record);

Timing time_recorded(engine::Stream& s, bool has_timestamps, int repeat);

template <class Record>
Timing time_work(engine::Device& device, int repeat, Record&& record) {
  engine::Stream s(device, 2);
  const bool ts = device.caps().timestamps;
  if (ts) s.timestamp();
  record(s);
  if (ts) s.timestamp();
  return time_recorded(s, ts, repeat);
}

std::string format_ms(const Stats& s);

// Wall time of `run` (one warm-up, then `repeat` timed calls): for graph entries, whose executor
// owns its command buffer. Runs longer than a second report progress on stderr, so that a
// minutes-long entry is not silent (stdout keeps the table).
template <class Run>
Stats time_calls(int repeat, Run&& run) {
  const int n = std::max(1, repeat);
  auto timed = [&] {
    const auto t0 = std::chrono::steady_clock::now();
    run();
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  };
  const double warm = timed();
  if (warm > 1000) std::fprintf(stderr, "    warm-up %.1f s; %d timed runs follow\n", warm / 1000, n);
  std::vector<double> ms;
  for (int i = 0; i < n; ++i) {
    ms.push_back(timed());
    if (ms.back() > 1000) std::fprintf(stderr, "    run %d/%d: %.1f s\n", i + 1, n, ms.back() / 1000);
  }
  return Stats::of(ms);
}

}  // namespace bench
