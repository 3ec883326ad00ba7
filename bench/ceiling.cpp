// SPDX-License-Identifier: MIT
#include "bench/ceiling.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "engine/error.h"
#include "kernels/copy.h"
#include "vmp_shaders.h"

namespace bench {
namespace {

struct FmaPush {  // mirrors `Push` in shaders/fma_peak.comp
  uint32_t invocations;
  uint32_t iterations;
  float m;
  float c;
};
static_assert(sizeof(FmaPush) == 16, "push block layout");
constexpr uint32_t kFmaLocal = 64;
constexpr double kFlopsPerIteration = 16 * 4 * 2;  // chains x steps x (mul + add)

// What one invocation of fma_peak.comp computes, in double.
double fma_ref(uint32_t gid, uint32_t iterations, float m, float c) {
  double s = 0;
  for (int j = 0; j < 16; ++j) {
    double a = double(gid % 7u) * 0.125 + j;
    for (uint64_t k = 0; k < uint64_t(iterations) * 4; ++k) a = a * m + c;
    s += a;
  }
  return s;
}

void measure_fma(engine::Device& device, int repeat, double target_ms, Ceilings& out) {
  const engine::Pipeline& p = device.pipeline(
      engine::PipelineDesc{&shaders::fma_peak, {engine::BindingKind::storage}, sizeof(FmaPush), {kFmaLocal, 1, 1}, {}});
  // CPU devices saturate with a few thousand invocations; GPUs need enough to fill every core.
  const uint32_t invocations = device.caps().type == engine::DeviceType::cpu ? 8192u : (1u << 20);
  engine::Buffer result(device, invocations * 4ull, engine::MemoryKind::device, "fma result");
  // m < 1 keeps every chain bounded (it converges to c / (1 - m)) whatever the iteration count.
  const float m = 0.9990234375f, c = 0.0009765625f;
  auto run = [&](uint32_t iterations, int reps) {
    return time_work(device, reps, [&](engine::Stream& s) {
      s.dispatch(p, {result.all()}, FmaPush{invocations, iterations, m, c}, engine::grid_1d(device, invocations, kFmaLocal));
    });
  };
  // Calibrate so that one run takes about target_ms.
  uint32_t iterations = 256;
  for (int i = 0; i < 8; ++i) {
    const double ms = run(iterations, 1).best_estimate_ms();
    if (ms > target_ms / 2) break;
    iterations = static_cast<uint32_t>(std::min(1e7, iterations * std::max(2.0, target_ms / std::max(ms, 0.01))));
  }
  out.fma = run(iterations, repeat);
  out.gflops = double(invocations) * iterations * kFlopsPerIteration / (out.fma.fastest_ms() * 1e6);

  std::vector<float> got(invocations);
  device.download(result, 0, got.data(), invocations * 4ull);
  for (uint32_t g = 0; g < 7 && g < invocations; ++g) {
    const double want = fma_ref(g, iterations, m, c);
    // Float chains stall a few ulps from the fixed point, so allow 1e-3 relative.
    if (!(std::fabs(got[g] - want) <= 1e-3 * std::fabs(want))) {
      out.failure = "fma_peak invocation " + std::to_string(g) + " gave " + std::to_string(got[g]) + ", expected " +
                    std::to_string(want);
      return;
    }
  }
  for (uint32_t g = 7; g < invocations; ++g)
    if (got[g] != got[g % 7]) {
      out.failure = "fma_peak invocation " + std::to_string(g) + " differs from invocation " + std::to_string(g % 7);
      return;
    }
}

void measure_copies(engine::Device& device, int repeat, uint64_t max_bytes, Ceilings& out) {
  const engine::Caps& caps = device.caps();
  // Large enough to leave every cache (64 MiB each way, twice the L3 of these CPUs), as large as the
  // elementwise entries it bounds, and no larger than one storage binding.
  const uint64_t bytes = std::min<uint64_t>(caps.max_storage_buffer_range, max_bytes) / 16 * 16;
  const uint32_t n = static_cast<uint32_t>(bytes / 4);
  engine::Buffer src(device, bytes, engine::MemoryKind::device, "copy source");
  engine::Buffer dst(device, bytes, engine::MemoryKind::device, "copy destination");
  std::vector<float> host(n);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> dist(-1.f, 1.f);
  for (float& v : host) v = dist(rng);
  device.upload(src, 0, host.data(), bytes);

  kernels::Copy copy(device);
  out.shader_copy = time_work(device, repeat, [&](engine::Stream& s) { copy.record(s, src.all(), dst.all(), n); });
  out.shader_copy_gbps = 2.0 * bytes / (out.shader_copy.fastest_ms() * 1e6);
  std::vector<float> back(n);
  device.download(dst, 0, back.data(), bytes);
  if (std::memcmp(back.data(), host.data(), bytes) != 0) {
    out.failure = "copy shader output differs from its source";
    return;
  }
  out.transfer_copy = time_work(device, repeat, [&](engine::Stream& s) { s.copy(src.all(), dst.all()); });
  out.transfer_copy_gbps = 2.0 * bytes / (out.transfer_copy.fastest_ms() * 1e6);
}

}  // namespace

Ceilings measure_ceilings(engine::Device& device, int repeat, bool tiny) {
  Ceilings c;
  measure_fma(device, repeat, tiny ? 20.0 : 100.0, c);
  if (c.failure.empty()) measure_copies(device, repeat, uint64_t(tiny ? 32 : 64) << 20, c);
  c.verified = c.failure.empty();
  return c;
}

}  // namespace bench
