// SPDX-License-Identifier: MIT
// Runs bench/torch_peer.py (PyTorch on the CPU, same shapes) and attaches its medians to the rows.
#pragma once
#include <string>
#include <vector>

#include "bench/entries.h"

namespace bench {

struct TorchPeer {
  bool ran = false;
  std::string why_not;   // when it did not run
  std::string interpreter, torch_version, blas;
  int threads = 0;
};

// The first python3 that imports torch (Debian's python3-torch lives on /usr/bin/python3, which need
// not be the first python3 on PATH), or "" if none does. Looked up once per process.
const std::string& torch_interpreter();

TorchPeer run_torch_peer(std::vector<Row>& rows, int repeat, const std::string& config, const std::string& script);

}  // namespace bench
