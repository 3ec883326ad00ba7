// SPDX-License-Identifier: MIT
#include "tests/skip.h"

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#ifndef VMP_SOURCE_DIR
#define VMP_SOURCE_DIR "."
#endif

namespace vmp_test {

bool skip_allowed(const std::string& tag) {
  const char* required = std::getenv("VMP_REQUIRE_ALL");
  if (!required || std::strcmp(required, "0") == 0) return true;
  const char* allowed = std::getenv("VMP_ALLOW_SKIP");
  std::stringstream list(allowed ? allowed : "");
  for (std::string t; std::getline(list, t, ',');)
    if (t == tag) return true;
  return false;
}

std::string shared_data(const std::string& sub) {
  const char* env = std::getenv("VMP_SHARED_DATA");
  const std::string root = env && *env ? env : std::string(VMP_SOURCE_DIR) + "/../shared/data";
  const std::string path = root + "/" + sub;
  return std::ifstream(path).good() ? path : "";
}

}  // namespace vmp_test
