// SPDX-License-Identifier: MIT
// Golden files from the PyTorch model of record (tests/torch_goldens.py), made on the fly.
#pragma once
#include <string>

namespace vmp_test {

// Path of a fresh golden file for `case_name`, or "" with `why` set when no python3 imports torch.
// With VMP_REQUIRE_TORCH=1 (CI) a missing torch is a test failure, not a skip.
std::string torch_golden(const std::string& case_name, std::string& why);
bool torch_required();

}  // namespace vmp_test
