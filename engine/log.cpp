// SPDX-License-Identifier: MIT
#include "engine/log.h"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>

namespace engine {
namespace {
LogLevel level_from_env() {
  const char* v = std::getenv("VMP_LOG");
  if (!v) return LogLevel::info;
  if (!std::strcmp(v, "debug")) return LogLevel::debug;
  if (!std::strcmp(v, "warn")) return LogLevel::warn;
  if (!std::strcmp(v, "error")) return LogLevel::error;
  if (!std::strcmp(v, "quiet")) return LogLevel::quiet;
  return LogLevel::info;
}
std::atomic<int>& level_slot() {
  static std::atomic<int> level{static_cast<int>(level_from_env())};
  return level;
}
std::mutex& log_mutex() {
  static std::mutex m;
  return m;
}
}  // namespace

void set_log_level(LogLevel level) { level_slot() = static_cast<int>(level); }
LogLevel log_level() { return static_cast<LogLevel>(level_slot().load()); }

void log(LogLevel level, const std::string& message) {
  if (static_cast<int>(level) < level_slot().load()) return;
  static const char* tags[] = {"debug: ", "", "warning: ", "error: "};
  std::lock_guard<std::mutex> lock(log_mutex());
  std::fprintf(stderr, "vmp: %s%s\n", tags[static_cast<int>(level)], message.c_str());
}

}  // namespace engine
