// SPDX-License-Identifier: MIT
#include "bench/vector_widths.h"

#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>

#include "engine/driver_knobs.h"
#include "vmp/io/json_file.h"

namespace bench {

namespace {

using nlohmann::json;

// Runs /proc/self/exe with args and LP_NATIVE_VECTOR_WIDTH=width, its stdout discarded; the exit status.
int run_child(const std::vector<std::string>& args, int width) {
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    setenv("LP_NATIVE_VECTOR_WIDTH", std::to_string(width).c_str(), 1);
    setenv("VMP_LOG", "warn", 1);
    const int null = open("/dev/null", O_WRONLY);
    if (null >= 0) dup2(null, STDOUT_FILENO);
    std::vector<char*> argv;
    std::string self = "vmp_bench";
    argv.push_back(self.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv("/proc/self/exe", argv.data());
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

json not_run(const std::string& why) {
  std::printf("\nvector widths: not compared: %s\n", why.c_str());
  return {{"ran", false}, {"why_not", why}};
}

}  // namespace

json compare_vector_widths(const engine::Device& dev, const Ceilings& c, const std::vector<Row>& rows,
                           const std::vector<std::string>& child_args) {
  const std::string& name = dev.caps().name;
  if (name.find("llvmpipe") == std::string::npos) return not_run("the device is not lavapipe (" + name + ")");
  // lavapipe's subgroups are its vector width in 32-bit lanes (test CapsTest.LavapipeRunsAtTheChosenVectorWidth).
  const int here = int(dev.caps().subgroup_size) * 32;
  const int other = here == 512 ? 256 : 512;
  if (other == 512 && !engine::host_has_avx512()) return not_run("this host has no AVX-512");

  namespace fs = std::filesystem;
  char dir_template[] = "/tmp/vmp_bench_widths_XXXXXX";
  if (!mkdtemp(dir_template)) return not_run("cannot make a temporary folder");
  const std::string report = std::string(dir_template) + "/other_width.json";
  std::vector<std::string> args = child_args;
  args.insert(args.end(), {"--json", report});
  std::printf("\nvector widths: the same entries again at %d bits, in a child process (lavapipe reads "
              "LP_NATIVE_VECTOR_WIDTH once per process)...\n", other);
  const int status = run_child(args, other);
  json child;
  std::string failure;
  if (status != 0 && !fs::exists(report)) {
    failure = "the child run exited with " + std::to_string(status);
  } else {
    try {
      child = vmp::parse_json(vmp::read_text_file(report, "the child's report"), report);
    } catch (const std::exception& e) {
      failure = e.what();
    }
  }
  std::error_code ec;
  fs::remove_all(dir_template, ec);
  if (!failure.empty()) return not_run(failure);

  const double child_gflops = child.at("ceilings").value("gflops", 0.0);
  std::map<std::string, json> theirs;
  for (const json& e : child.at("entries")) theirs[e.value("name", "")] = e;
  std::printf("  arithmetic ceiling: %.1f GFLOP/s at %d bits, %.1f at %d bits\n", c.gflops, here, child_gflops, other);
  std::printf("  %-44s %12s %12s %9s   (median time per run; speed > 1: 512 bits is faster)\n", "entry",
              (std::to_string(here) + " bits").c_str(), (std::to_string(other) + " bits").c_str(), "speed");
  json entries = json::array();
  for (const Row& r : rows) {
    const auto it = theirs.find(r.name);
    if (!r.ok || it == theirs.end() || !it->second.value("ok", false)) continue;
    const json& t = it->second.at("timing");
    const double ms_here = r.timing.best_estimate_ms();
    const double ms_other = (t.contains("gpu_ms") ? t.at("gpu_ms") : t.at("wall_ms")).value("median", 0.0);
    if (ms_here <= 0 || ms_other <= 0) continue;
    const double ms_512 = here == 512 ? ms_here : ms_other, ms_256 = here == 512 ? ms_other : ms_here;
    std::printf("  %-44s %9.3f ms %9.3f ms %8.2fx\n", r.name.c_str(), ms_here, ms_other, ms_256 / ms_512);
    entries.push_back({{"name", r.name}, {"ms_512", ms_512}, {"ms_256", ms_256}, {"speed_512_vs_256", ms_256 / ms_512}});
  }
  return {{"ran", true}, {"this_run_bits", here}, {"child_bits", other}, {"ceiling_gflops_this_run", c.gflops},
          {"ceiling_gflops_child", child_gflops}, {"entries", entries}};
}

}  // namespace bench
