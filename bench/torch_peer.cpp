// SPDX-License-Identifier: MIT
#include "bench/torch_peer.h"

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <unistd.h>

namespace bench {
namespace {

std::string run_command(const std::string& cmd, int& status) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) {
    status = -1;
    return out;
  }
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  status = pclose(p);
  return out;
}

}  // namespace

const std::string& torch_interpreter() {
  static const std::string found = [] {
    for (const char* cand : {"/usr/bin/python3", "python3"}) {
      int status = 0;
      run_command(std::string(cand) + " -c 'import torch' >/dev/null 2>&1", status);
      if (status == 0) return std::string(cand);
    }
    return std::string();
  }();
  return found;
}

TorchPeer run_torch_peer(std::vector<Row>& rows, int repeat, const std::string& config, const std::string& script) {
  TorchPeer peer;
  peer.interpreter = torch_interpreter();
  if (peer.interpreter.empty()) {
    peer.why_not = "no python3 that imports torch (Debian: apt-get install python3-torch libopenblas0-openmp)";
    return peer;
  }
  // The peer at its best (docs/CPU_PEERS.md): OpenBLAS picks its own kernel (no preset core type),
  // the OpenMP build of OpenBLAS where it is installed (its pthread build busy-waits against torch's
  // OpenMP pool on few cores), and OpenMP's wait policy as PyTorch leaves it.
  std::string env = "env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE -u OMP_WAIT_POLICY";
  for (const char* dir : {"/usr/lib/x86_64-linux-gnu/openblas-openmp", "/usr/lib/aarch64-linux-gnu/openblas-openmp"})
    if (std::filesystem::is_directory(dir)) {
      const char* old = std::getenv("LD_LIBRARY_PATH");
      env += std::string(" LD_LIBRARY_PATH=") + dir + (old && *old ? std::string(":") + old : "");
      break;
    }
  // The entries this run measured, so that a --filter narrows the peer's work too.
  const std::filesystem::path names = std::filesystem::temp_directory_path() / ("vmp_bench_peer_entries_" + std::to_string(::getpid()));
  {
    std::ofstream f(names);
    for (const Row& r : rows) f << r.name << '\n';
  }
  const std::string cmd = env + " " + peer.interpreter + " '" + script + "' --repeat " + std::to_string(std::max(3, repeat)) +
                          " --config " + config + " --entries '" + names.string() + "'";
  int status = 0;
  const std::string out = run_command(cmd + " 2>/dev/null", status);
  std::filesystem::remove(names);
  if (status != 0) {
    peer.why_not = "the PyTorch peer script failed (" + cmd + ")";
    return peer;
  }
  try {
    const auto j = nlohmann::json::parse(out);
    peer.torch_version = j.value("torch", "");
    peer.threads = j.value("threads", 0);
    for (const auto& lib : j.at("blas")) peer.blas += (peer.blas.empty() ? "" : ", ") + lib.get<std::string>();
    for (Row& r : rows) {
      auto it = j.at("entries").find(r.name);
      if (it == j.at("entries").end()) continue;
      r.torch_ms = it->at("median_ms").get<double>();
      r.torch_mode = it->value("mode", "");
      r.torch_eager_ms = it->value("eager_ms", 0.0);
    }
    peer.ran = true;
  } catch (const std::exception& e) {
    peer.why_not = std::string("could not read the PyTorch peer's output: ") + e.what();
  }
  return peer;
}

}  // namespace bench
