// SPDX-License-Identifier: MIT
#include "vmp/io/json_file.h"

#include <fstream>
#include <sstream>

#include "engine/error.h"

namespace vmp {

std::string read_text_file(const std::string& path, const std::string& what, const std::string& hint) {
  std::ifstream in(path, std::ios::binary);
  if (!in) VMP_FAIL("cannot open " + what + hint);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

nlohmann::json parse_json(const std::string& text, const std::string& what, const std::string& hint) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    VMP_FAIL(what + ": not valid JSON (" + e.what() + ")" + hint);
  }
}

}  // namespace vmp
