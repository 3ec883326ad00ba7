// SPDX-License-Identifier: MIT
// vmp_bench: measures the device's ceilings and vmp's kernels on it, each figure beside the ceiling
// that bounds it, measured in the same run, and (with --torch) beside PyTorch on the CPU.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "bench/ceiling.h"
#include "bench/entries.h"
#include "bench/json_report.h"
#include "bench/stage_goldens.h"
#include "bench/torch_peer.h"
#include "bench/vector_widths.h"
#include "engine/device.h"
#include "engine/error.h"
#include "vmp/model/model_folder.h"

#ifndef VMP_TORCH_GOLDENS_SCRIPT
#define VMP_TORCH_GOLDENS_SCRIPT "tests/torch_goldens.py"
#endif
#ifndef VMP_TORCH_PEER_SCRIPT
#define VMP_TORCH_PEER_SCRIPT "bench/torch_peer.py"
#endif

namespace {

// An installed vmp_bench uses the peer script installed beside it (PREFIX/share/vmp/bench), so that it
// keeps working when the source tree it was built from is gone; a build-tree one uses the source's.
std::string bench_script(const char* file, const char* in_source_tree) {
  const std::string share = vmp::installed_share_dir();
  if (!share.empty()) {
    std::error_code ec;
    const auto installed = std::filesystem::path(share) / "bench" / file;
    if (std::filesystem::is_regular_file(installed, ec)) return std::filesystem::weakly_canonical(installed, ec).string();
  }
  return in_source_tree;
}

std::string default_torch_script() { return bench_script("torch_peer.py", VMP_TORCH_PEER_SCRIPT); }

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

void print_ceilings(const bench::Ceilings& c, int repeat) {
  std::printf("\nceilings (the fastest of %d runs: a bound is the best the device did)\n", repeat);
  auto line = [](const char* name, const bench::Timing& t, double rate, const char* unit) {
    std::printf("  %-48s %9.3f ms %9.2f %-8s (gpu %s | wall %s)\n", name, t.fastest_ms(), rate, unit,
                t.has_gpu ? bench::format_ms(t.gpu_ms).c_str() : "n/a", bench::format_ms(t.wall_ms).c_str());
  };
  line("arithmetic (fp32 mul+add chains)", c.fma, c.gflops, "GFLOP/s");
  line("memory: shader copy", c.shader_copy, c.shader_copy_gbps, "GB/s");
  line("memory: vkCmdCopyBuffer", c.transfer_copy, c.transfer_copy_gbps, "GB/s");
}

void print_torch(const bench::TorchPeer& peer, const std::vector<bench::Row>& rows) {
  std::printf("\nPyTorch CPU peer");
  if (!peer.ran) {
    std::printf(": not measured (%s)\n", peer.why_not.c_str());
    return;
  }
  std::printf(" (torch %s, %d threads, %s; BLAS %s)\n", peer.torch_version.c_str(), peer.threads,
              peer.interpreter.c_str(), peer.blas.c_str());
  std::printf("  PyTorch at its fastest mode per entry (named); beside it eager NCHW, the peer vmp_bench used before\n");
  for (const bench::Row& r : rows)
    if (r.ok && r.torch_ms > 0) {
      const double vmp_ms = r.timing.best_estimate_ms();
      std::printf("  %-48s vmp %9.3f ms | PyTorch %9.3f ms, vmp speed %5.2fx (%s)", r.name.c_str(), vmp_ms, r.torch_ms,
                  r.torch_ms / vmp_ms, r.torch_mode.empty() ? "one mode" : r.torch_mode.c_str());
      if (r.torch_eager_ms > 0) std::printf(" | eager NCHW %9.3f ms, %5.2fx", r.torch_eager_ms, r.torch_eager_ms / vmp_ms);
      std::printf("\n");
    }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"vmp_bench: vmp's kernels on a Vulkan device, each figure beside the device's own measured ceiling"};
  std::string mode = "all", device_sel, json_path, torch_script = default_torch_script();
  std::vector<std::string> compare;
  bool list = false, ceiling_only = false, torch = false, vector_widths = false;
  bench::Options opt;
  app.add_option("mode", mode, "ceiling | kernels | stages | pipeline | all (default all)")
      ->check(CLI::IsMember({"ceiling", "kernels", "stages", "pipeline", "all"}));
  app.add_flag("--list-devices", list, "list Vulkan devices and exit");
  app.add_option("--device", device_sel, "device index or name substring (default: VMP_DEVICE, else the best GPU)");
  app.add_flag("--ceiling", ceiling_only, "same as the mode `ceiling`");
  app.add_option("--config", opt.config, "base: the paper's sizes; tiny: small shapes (CI)")
      ->check(CLI::IsMember({"base", "tiny"}));
  app.add_option("--filter", opt.filter, "run only entries whose name matches this regular expression");
  app.add_option("--repeat", opt.repeat, "timed runs per entry, after one warm-up run (default 5)")
      ->check(CLI::Range(1, 1000));
  app.add_option("--json", json_path, "also write everything measured to this JSON file");
  app.add_option("--compare", compare, "print per-entry ratios between two --json files, then exit")
      ->expected(2)
      ->check(CLI::ExistingFile);
  app.add_flag("--profile", opt.profile, "print per-node GPU times for graph entries (also VMP_PROFILE=1)");
  app.add_flag("--torch", torch, "also time the same entries with PyTorch on the CPU and print the ratios");
  app.add_flag("--vector-widths", vector_widths,
               "on lavapipe, also time the same entries at its other vector width (256 <-> 512 bits; a child "
               "process) and print both");
  app.add_option("--torch-script", torch_script, "path of bench/torch_peer.py (default: the installed one, else the source tree's)")->group("");
  app.add_option("--break", opt.break_pattern, "test-only: corrupt matching entries' output before verification")
      ->group("");
  CLI11_PARSE(app, argc, argv);
  if (ceiling_only) mode = "ceiling";

  try {
    if (!compare.empty()) return bench::compare_reports(compare[0], compare[1]);
    if (list) return list_devices();
    bench::Session::install_interrupt_handler();
    engine::DeviceOptions dopt;
    dopt.selector = device_sel;
    engine::Device dev(dopt);
    bench::print_header(dev, opt);

    bench::Ceilings c = bench::measure_ceilings(dev, opt.repeat, opt.config == "tiny");
    if (!c.verified) {
      std::printf("  ceiling kernels FAILED: %s\n", c.failure.c_str());
      return 1;
    }
    print_ceilings(c, opt.repeat);
    bench::Session session(dev, opt, c);
    session.set_goldens(std::make_shared<bench::StageGoldens>(session, bench_script("torch_goldens.py", VMP_TORCH_GOLDENS_SCRIPT)));
    if (mode == "kernels" || mode == "all") {
      bench::bench_elementwise(session);
      bench::bench_gemm(session);
      bench::bench_transformer(session);
      bench::bench_conv(session);
      bench::bench_mobile(session);
    }
    if (mode == "stages" || mode == "all") {
      bench::bench_hrnet(session);
      bench::bench_smpl(session);
      bench::bench_motion(session);
      bench::bench_video(session);
      bench::bench_blazepose(session);
    }
    if (mode == "pipeline" || mode == "all") bench::bench_pipeline(session);
    bench::TorchPeer peer;
    if (torch && !bench::Session::interrupted()) {
      std::printf("\nrunning the PyTorch CPU peer...\n");
      std::fflush(stdout);
      peer = bench::run_torch_peer(session.rows(), opt.repeat, opt.config, torch_script);
      print_torch(peer, session.rows());
    }
    nlohmann::json widths;
    if (vector_widths && !bench::Session::interrupted()) {
      std::vector<std::string> child = {mode, "--config", opt.config, "--repeat", std::to_string(opt.repeat)};
      if (!opt.filter.empty()) child.insert(child.end(), {"--filter", opt.filter});
      if (!device_sel.empty()) child.insert(child.end(), {"--device", device_sel});
      widths = bench::compare_vector_widths(dev, c, session.rows(), child);
    }
    if (bench::Session::interrupted()) std::printf("\ninterrupted: the figures above are what was measured\n");
    if (!json_path.empty()) bench::write_report(json_path, dev, opt, c, session.rows(), peer, widths);
    if (session.any_failed()) {
      std::printf("\nFAILED: at least one entry did not match its reference (CPU reference or PyTorch golden)\n");
      return 1;
    }
    return bench::Session::interrupted() ? 130 : 0;
  } catch (const engine::Error& e) {
    std::fprintf(stderr, "vmp_bench: %s (%s)\n", e.what(), e.where().c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vmp_bench: %s\n", e.what());
    return 1;
  }
}
