// SPDX-License-Identifier: MIT
#pragma once
#include <string>

namespace engine {

enum class LogLevel { debug = 0, info = 1, warn = 2, error = 3, quiet = 4 };

// Messages at or above the level go to stderr, prefixed "vmp: ". The level comes from VMP_LOG
// (debug|info|warn|error|quiet), default info; set_log_level overrides it.
void set_log_level(LogLevel level);
LogLevel log_level();
void log(LogLevel level, const std::string& message);

inline void log_debug(const std::string& m) { log(LogLevel::debug, m); }
inline void log_info(const std::string& m) { log(LogLevel::info, m); }
inline void log_warn(const std::string& m) { log(LogLevel::warn, m); }
inline void log_error(const std::string& m) { log(LogLevel::error, m); }

}  // namespace engine
