// SPDX-License-Identifier: MIT
// vmp_bench entries: each verifies its kernel once against the CPU reference, then times it.
#pragma once
#include <string>
#include <vector>

#include "bench/ceiling.h"
#include "bench/timing.h"

namespace bench {

struct Row {
  std::string name;
  Timing timing;
  double work = 0;  // flops, or bytes when memory_bound, per run
  bool memory_bound = false;
  bool ok = true;
  std::string note;  // why it FAILED
};

void print_row(const Row& r, const Ceilings& c);

std::vector<float> random_floats(size_t n, uint32_t seed);
// Per-element |got - want| <= tol * (1 + |want|); says where it is not.
bool matches(const std::vector<float>& got, const std::vector<float>& want, float tol, std::string& why);

std::vector<Row> bench_elementwise(engine::Device& dev, int repeat);
std::vector<Row> bench_gemm(engine::Device& dev, int repeat);

}  // namespace bench
