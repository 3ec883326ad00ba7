// SPDX-License-Identifier: MIT
#include "tests/torch_golden.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cctype>
#include <cstdlib>
#include <cstring>

#ifndef VMP_SOURCE_DIR
#define VMP_SOURCE_DIR "."
#endif

namespace vmp_test {

std::string torch_golden(std::string& why, const std::string& case_name, const std::string& extra) {
  // Debian's python3-torch is on the system interpreter, not necessarily the first python3 on PATH.
  std::string python;
  for (const char* cand : {"/usr/bin/python3", "python3"})
    if (std::system((std::string(cand) + " -c 'import torch' >/dev/null 2>&1").c_str()) == 0) {
      python = cand;
      break;
    }
  if (python.empty()) {
    why = "no python3 that imports torch (Debian: apt-get install python3-torch)";
    return "";
  }
  // One file per case, arguments and process: suites running at once (ctest -j) must not share one.
  std::string tag = case_name + "_" + extra;
  for (char& c : tag)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  const std::string out = testing::TempDir() + "/vmp_golden_" + tag.substr(0, 80) + "_" + std::to_string(getpid()) + ".safetensors";
  const std::string cmd = python + " " + VMP_SOURCE_DIR + "/tests/torch_goldens.py " + case_name + " " + out + " " + extra;
  if (std::system(cmd.c_str()) != 0) {
    why = "the golden script failed: " + cmd;
    return "";
  }
  return out;
}

}  // namespace vmp_test
