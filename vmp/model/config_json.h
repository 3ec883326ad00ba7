// SPDX-License-Identifier: MIT
// The model configs that travel as JSON in a safetensors file's __metadata__["config"]: parsing and
// reading keys with errors that say which config and which key (never a bare nlohmann exception).
#pragma once
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/error.h"

namespace vmp {

// `what` names the config in errors ("motion config").
class ConfigJson {
 public:
  ConfigJson(const std::string& text, std::string what) : what_(std::move(what)) {
    try {
      j_ = nlohmann::json::parse(text);
    } catch (const std::exception& e) {
      VMP_FAIL(what_ + " is not valid JSON: " + e.what());
    }
    if (!j_.is_object()) VMP_FAIL(what_ + " must be a JSON object");
  }
  // Leaves `v` as it is when the key is missing.
  void get(const char* key, uint32_t& v) const {
    if (!j_.contains(key)) return;
    if (!j_[key].is_number_unsigned()) VMP_FAIL(what_ + ": '" + key + "' must be a non-negative integer");
    v = j_[key].get<uint32_t>();
  }
  void get(const char* key, float& v) const {
    if (!j_.contains(key)) return;
    if (!j_[key].is_number()) VMP_FAIL(what_ + ": '" + key + "' must be a number");
    const double d = j_[key].get<double>();
    // Checked in double: a value past float's range would make the conversion undefined.
    if (!(std::fabs(d) <= 3.0e38)) VMP_FAIL(what_ + ": '" + key + "' is out of range");
    v = static_cast<float>(d);
  }
  void get(const char* key, std::string& v) const {
    if (!j_.contains(key)) return;
    if (!j_[key].is_string()) VMP_FAIL(what_ + ": '" + key + "' must be a string");
    v = j_[key].get<std::string>();
  }
  void get(const char* key, std::vector<uint32_t>& v) const {
    if (!j_.contains(key)) return;
    const auto& a = j_[key];
    if (!a.is_array()) VMP_FAIL(what_ + ": '" + key + "' must be a list of non-negative integers");
    v.clear();
    for (const auto& x : a) {
      if (!x.is_number_unsigned()) VMP_FAIL(what_ + ": '" + key + "' must be a list of non-negative integers");
      v.push_back(x.get<uint32_t>());
    }
  }

 private:
  nlohmann::json j_;
  std::string what_;
};

}  // namespace vmp
