// SPDX-License-Identifier: MIT
// Reading the small JSON files the tools take (box files, rig maps, dataset indexes, captures, labels)
// with errors that name the file and say what is wrong with it.
#pragma once
#include <string>

#include <nlohmann/json.hpp>

namespace vmp {

// The whole file as text. `what` names it in the error ("the rig map 'm.json'"); `hint`, when given,
// is appended to say what the user may have meant.
std::string read_text_file(const std::string& path, const std::string& what, const std::string& hint = "");

// The parsed text; on a syntax error fails with "WHAT: not valid JSON (parser's detail)" and `hint`.
nlohmann::json parse_json(const std::string& text, const std::string& what, const std::string& hint = "");

}  // namespace vmp
