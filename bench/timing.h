// SPDX-License-Identifier: MIT
// Timing for vmp_bench: a recorded stream is run once untimed (warm-up), then `repeat` times, each
// measured both by GPU timestamps around the work and by the wall clock around submit+wait.
#pragma once
#include <algorithm>
#include <chrono>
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
// owns its command buffer.
template <class Run>
Stats time_calls(int repeat, Run&& run) {
  run();
  std::vector<double> ms;
  for (int i = 0; i < std::max(1, repeat); ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    run();
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  return Stats::of(ms);
}

}  // namespace bench
