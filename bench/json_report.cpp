// SPDX-License-Identifier: MIT
#include "bench/json_report.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <thread>

#include "engine/error.h"
#include "vmp_revision.h"  // VMP_GIT_REVISION, written at every build (bench/revision.cmake)

#ifndef VMP_BUILD_TYPE
#define VMP_BUILD_TYPE "unknown"
#endif

namespace bench {
namespace {

using nlohmann::json;

std::string cpu_model() {
  std::ifstream f("/proc/cpuinfo");
  std::string line, model = "unknown CPU", family, mdl;
  while (std::getline(f, line)) {
    auto value = [&] { auto p = line.find(':'); return p == std::string::npos ? std::string() : line.substr(p + 2); };
    if (line.rfind("model name", 0) == 0 && model == "unknown CPU") model = value();
    if (line.rfind("cpu family", 0) == 0 && family.empty()) family = value();
    if (line.rfind("model\t", 0) == 0 && mdl.empty()) mdl = value();
  }
  if (!family.empty()) model += " (family " + family + ", model " + mdl + ")";
  return model;
}

std::string env_or(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v ? v : fallback;
}

json stats(const Stats& s) { return {{"median", s.median}, {"min", s.min}, {"max", s.max}}; }
json timing(const Timing& t) {
  json j = {{"wall_ms", stats(t.wall_ms)}};
  if (t.has_gpu) j["gpu_ms"] = stats(t.gpu_ms);
  return j;
}

}  // namespace

void print_header(const engine::Device& d, const Options& opt) {
  std::printf("vmp_bench %s (%s build), config %s, %d timed runs per entry\n", VMP_GIT_REVISION, VMP_BUILD_TYPE,
              opt.config.c_str(), opt.repeat);
  std::printf("device %u: %s\n", d.index(), d.caps().summary().c_str());
  std::printf("host: %s, %u hardware threads | LP_NUM_THREADS=%s LP_NATIVE_VECTOR_WIDTH=%s\n", cpu_model().c_str(),
              std::thread::hardware_concurrency(), env_or("LP_NUM_THREADS", "(unset)").c_str(),
              env_or("LP_NATIVE_VECTOR_WIDTH", "(unset)").c_str());
}

void write_report(const std::string& path, const engine::Device& dev, const Options& opt, const Ceilings& c,
                  const std::vector<Row>& rows, const TorchPeer& peer, const json& vector_widths) {
  json j;
  j["vmp_bench"] = {{"revision", VMP_GIT_REVISION}, {"build_type", VMP_BUILD_TYPE}, {"config", opt.config},
                    {"repeat", opt.repeat}, {"filter", opt.filter}};
  const engine::Caps& caps = dev.caps();
  j["device"] = {{"index", dev.index()}, {"name", caps.name}, {"driver", caps.driver},
                 {"type", engine::device_type_name(caps.type)}, {"summary", caps.summary()},
                 {"subgroup_size", caps.subgroup_size}, {"max_shared_memory", caps.max_shared_memory},
                 {"max_storage_buffer_range", caps.max_storage_buffer_range}, {"fp16", caps.fp16_arithmetic}};
  j["host"] = {{"cpu", cpu_model()}, {"threads", std::thread::hardware_concurrency()},
               {"LP_NUM_THREADS", env_or("LP_NUM_THREADS", "")},
               {"LP_NATIVE_VECTOR_WIDTH", env_or("LP_NATIVE_VECTOR_WIDTH", "")}};
  j["ceilings"] = {{"gflops", c.gflops}, {"shader_copy_gbps", c.shader_copy_gbps},
                   {"transfer_copy_gbps", c.transfer_copy_gbps}, {"fma", timing(c.fma)},
                   {"shader_copy", timing(c.shader_copy)}, {"transfer_copy", timing(c.transfer_copy)}};
  json entries = json::array();
  for (const Row& r : rows) {
    json e = {{"name", r.name}, {"group", r.group}, {"ok", r.ok}, {"verified", r.verified},
              {"bound", r.memory_bound ? "memory" : "compute"}};
    if (!r.verified && r.ok) e["unverified_why"] = r.unverified_why;
    if (!r.ok) {
      e["failure"] = r.note;
    } else {
      const double ceiling = r.memory_bound ? c.shader_copy_gbps : c.gflops;
      e.update({{"timing", timing(r.timing)}, {"work", r.work}, {"rate", r.rate()},
                {"unit", r.memory_bound ? "GB/s" : "GFLOP/s"}, {"ceiling", ceiling}, {"ratio", r.rate() / ceiling}});
      if (r.items > 0 && r.timing.wall_ms.median > 0)
        e.update({{"items", r.items}, {"item_unit", r.item_unit}, {"items_per_s", r.items * 1000.0 / r.timing.wall_ms.median}});
      if (r.tflite_ms > 0)
        e.update({{"tflite_ms", r.tflite_ms}, {"speed_vs_tflite", r.tflite_ms / r.timing.best_estimate_ms()}});
      if (r.torch_ms > 0)
        e.update({{"torch_ms", r.torch_ms}, {"torch_mode", r.torch_mode}, {"speed_vs_torch", r.torch_ms / r.timing.best_estimate_ms()}});
      if (r.torch_eager_ms > 0)
        e.update({{"torch_eager_ms", r.torch_eager_ms}, {"speed_vs_torch_eager", r.torch_eager_ms / r.timing.best_estimate_ms()}});
    }
    entries.push_back(e);
  }
  j["entries"] = entries;
  j["torch"] = {{"ran", peer.ran}, {"why_not", peer.why_not}, {"version", peer.torch_version},
                {"threads", peer.threads}, {"blas", peer.blas}};
  if (!vector_widths.is_null()) j["vector_widths"] = vector_widths;
  const std::string tmp = path + ".partial";
  {
    std::ofstream f(tmp);
    if (!f) VMP_FAIL("cannot write " + tmp);
    f << j.dump(2) << "\n";
    if (!f) VMP_FAIL("writing " + tmp + " failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) VMP_FAIL("cannot rename " + tmp + " to " + path);
  std::printf("\nwrote %s\n", path.c_str());
}

int compare_reports(const std::string& a, const std::string& b) {
  auto load = [](const std::string& p) {
    std::ifstream f(p);
    try {
      return json::parse(f);
    } catch (const std::exception& e) {
      VMP_FAIL(p + " is not a vmp_bench JSON report: " + e.what());
    }
  };
  const json ja = load(a), jb = load(b);
  std::map<std::string, json> before;
  for (const auto& e : ja.at("entries")) before[e.at("name").get<std::string>()] = e;
  std::printf("%-44s %12s %12s %8s\n", "entry", "A", "B", "B/A");
  for (const auto& e : jb.at("entries")) {
    const std::string name = e.at("name");
    auto it = before.find(name);
    if (it == before.end() || !e.value("ok", false) || !it->second.value("ok", false)) {
      std::printf("%-44s %12s %12s %8s\n", name.c_str(), it == before.end() ? "-" : "", e.value("ok", false) ? "" : "FAILED", "");
      continue;
    }
    const double ra = it->second.at("rate"), rb = e.at("rate");
    const std::string unit = e.value("unit", "");
    std::printf("%-44s %8.2f %-3s %8.2f %-3s %7.2fx\n", name.c_str(), ra, unit == "GB/s" ? "GB" : "GF", rb,
                unit == "GB/s" ? "GB" : "GF", ra > 0 ? rb / ra : 0.0);
  }
  std::printf("(B/A > 1: B is faster. A = %s, B = %s)\n", a.c_str(), b.c_str());
  return 0;
}

}  // namespace bench
