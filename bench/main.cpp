// SPDX-License-Identifier: MIT
// vmp_bench: measures the device's ceilings and vmp's kernels on it, each figure beside the ceiling
// that bounds it, measured in the same run.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "bench/ceiling.h"
#include "bench/entries.h"
#include "bench/timing.h"
#include "engine/device.h"
#include "engine/error.h"
#include "engine/log.h"
#include "kernels/copy.h"
#include "kernels/scaled_add.h"

#ifndef VMP_BUILD_TYPE
#define VMP_BUILD_TYPE "unknown"
#endif
#ifndef VMP_GIT_REVISION
#define VMP_GIT_REVISION "unknown"
#endif

namespace {

std::string cpu_model() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("model name", 0) == 0) {
      auto p = line.find(':');
      if (p != std::string::npos) return line.substr(p + 2);
    }
  return "unknown CPU";
}

std::string env_or(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v ? v : fallback;
}

void print_header(const engine::Device& d) {
  std::printf("vmp_bench %s (%s build)\n", VMP_GIT_REVISION, VMP_BUILD_TYPE);
  std::printf("device %u: %s\n", d.index(), d.caps().summary().c_str());
  std::printf("host: %s, %u hardware threads | LP_NUM_THREADS=%s LP_NATIVE_VECTOR_WIDTH=%s\n", cpu_model().c_str(),
              std::thread::hardware_concurrency(), env_or("LP_NUM_THREADS", "(unset)").c_str(),
              env_or("LP_NATIVE_VECTOR_WIDTH", "(unset)").c_str());
}

int list_devices() {
  auto devices = engine::Device::list();
  if (devices.empty()) {
    std::fprintf(stderr, "vmp_bench: no Vulkan device found\n");
    return 1;
  }
  const uint32_t chosen = engine::choose_device(devices, "");
  for (auto& d : devices)
    std::printf("%c %u: %s\n", d.index == chosen ? '*' : ' ', d.index, d.caps.summary().c_str());
  std::printf("(* = default choice; select with --device N|NAME or VMP_DEVICE)\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"vmp_bench: vmp's kernels on a Vulkan device, each figure beside the device's measured ceiling"};
  std::string mode = "all";
  std::string device_sel;
  bool list = false, ceiling_only = false;
  int repeat = 5;
  app.add_option("mode", mode, "what to run: ceiling | kernels | all")
      ->check(CLI::IsMember({"ceiling", "kernels", "all"}));
  app.add_flag("--list-devices", list, "list Vulkan devices and exit");
  app.add_option("--device", device_sel, "device index or name substring (default: VMP_DEVICE, else the best GPU)");
  app.add_flag("--ceiling", ceiling_only, "measure only the device's arithmetic and memory ceilings");
  app.add_option("--repeat", repeat, "timed runs per entry (after one warm-up run)")->check(CLI::Range(1, 1000));
  CLI11_PARSE(app, argc, argv);
  if (ceiling_only) mode = "ceiling";

  try {
    if (list) return list_devices();
    engine::DeviceOptions opt;
    opt.selector = device_sel;
    engine::Device dev(opt);
    print_header(dev);

    std::printf("\nceilings (median of %d runs)\n", repeat);
    bench::Ceilings c = bench::measure_ceilings(dev, repeat);
    if (!c.verified) {
      std::printf("  FAILED: %s\n", c.failure.c_str());
      return 1;
    }
    std::printf("  %-34s %10.3f ms %9.2f GFLOP/s   (gpu %s | wall %s)\n", "arithmetic (fp32 mul+add chains)",
                c.fma.best_estimate_ms(), c.gflops, bench::format_ms(c.fma.gpu_ms).c_str(),
                bench::format_ms(c.fma.wall_ms).c_str());
    std::printf("  %-34s %10.3f ms %9.2f GB/s      (gpu %s | wall %s)\n", "memory: shader copy 128 MiB",
                c.shader_copy.best_estimate_ms(), c.shader_copy_gbps, bench::format_ms(c.shader_copy.gpu_ms).c_str(),
                bench::format_ms(c.shader_copy.wall_ms).c_str());
    std::printf("  %-34s %10.3f ms %9.2f GB/s      (gpu %s | wall %s)\n", "memory: vkCmdCopyBuffer 128 MiB",
                c.transfer_copy.best_estimate_ms(), c.transfer_copy_gbps,
                bench::format_ms(c.transfer_copy.gpu_ms).c_str(), bench::format_ms(c.transfer_copy.wall_ms).c_str());
    if (mode == "ceiling") return 0;

    bool failed = false;
    std::printf("\nkernels: elementwise (memory-bound; ratio to the shader-copy ceiling)\n");
    for (const bench::Row& r : bench::bench_elementwise(dev, repeat)) {
      bench::print_row(r, c);
      failed |= !r.ok;
    }
    std::printf("\nkernels: GEMM (compute-bound; ratio to the arithmetic ceiling)\n");
    for (const bench::Row& r : bench::bench_gemm(dev, repeat)) {
      bench::print_row(r, c);
      failed |= !r.ok;
    }
    return failed ? 1 : 0;
  } catch (const engine::Error& e) {
    std::fprintf(stderr, "vmp_bench: %s (%s)\n", e.what(), e.where().c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vmp_bench: %s\n", e.what());
    return 1;
  }
}
