// SPDX-License-Identifier: MIT
// Golden files from the PyTorch model of record (tests/torch_goldens.py), made on the fly.
#pragma once
#include <gtest/gtest.h>

#include <string>

#include "tests/kernel_check.h"
#include "tests/skip.h"

namespace vmp_test {

// Path of a fresh golden file for `case_name`, or "" with `why` set when no python3 imports torch.
// With VMP_REQUIRE_ALL=1 (CI) a missing torch is a test failure, not a skip (tests/skip.h).
// `extra` is appended to the script's command line (an input file, for some cases).
std::string torch_golden(std::string& why, const std::string& case_name, const std::string& extra = "");

// The model stages' agreement with PyTorch (issue 7): normalized RMS error 1e-4, per element
// |d| <= 1e-3 (1 + |want|).
inline Tol model_tolerance() {
  Tol tol;
  tol.nmse = 1e-8;
  tol.abs = tol.rel = 1e-3;
  return tol;
}

}  // namespace vmp_test

// In a test body: declares `var` as the golden file's path, or skips the test with the tag "torch"
// (a failure under VMP_REQUIRE_ALL=1) when torch is not there.
#define VMP_TORCH_GOLDEN(var, ...)                     \
  std::string var;                                     \
  {                                                    \
    std::string why_;                                  \
    var = ::vmp_test::torch_golden(why_, __VA_ARGS__); \
    if (var.empty()) VMP_SKIP("torch", why_);          \
  }
