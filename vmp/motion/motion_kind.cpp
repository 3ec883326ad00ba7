// SPDX-License-Identifier: MIT
#include "vmp/motion/motion_kind.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>

namespace vmp {
namespace {

bool starts_with(const std::string& s, const std::string& prefix) { return s.compare(0, prefix.size(), prefix) == 0; }

std::vector<std::string> split_underscores(const std::string& s) {
  std::vector<std::string> parts(1);
  for (char c : s) {
    if (c == '_')
      parts.emplace_back();
    else
      parts.back().push_back(c);
  }
  return parts;
}

bool is_number(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

// Bandai's contents, HDM05's classes and CMU's named sets, by the start of their names.
const char* kind_of_action(const std::string& a) {
  static const std::vector<std::pair<const char*, const char*>> table = {
      {"walk", "walks and runs"},      {"run", "walks and runs"},        {"dash", "walks and runs"},
      {"jog", "walks and runs"},       {"sneak", "walks and runs"},      {"hop", "jumps and hops"},
      {"jump", "jumps and hops"},      {"dance", "dance"},               {"salsa", "dance"},
      {"indian", "dance"},             {"punch", "strikes and kicks"},   {"kick", "strikes and kicks"},
      {"slash", "strikes and kicks"},  {"martial", "strikes and kicks"}, {"depositFloor", "floor work"},
      {"lieDown", "floor work"},       {"squat", "exercises"},           {"elbowToKnee", "exercises"},
      {"bow", "gestures"},             {"bye", "gestures"},              {"guide", "gestures"},
      {"respond", "gestures"},         {"call", "gestures"},             {"wave", "gestures"},
      {"raise", "gestures"},           {"grab", "gestures"},             {"rotateArms", "gestures"}};
  for (const auto& [prefix, kind] : table)
    if (starts_with(a, prefix)) return kind;
  return nullptr;
}

}  // namespace

const std::vector<std::string>& motion_kinds() {
  static const std::vector<std::string> kinds = {"walks and runs", "jumps and hops", "dance",     "gestures",
                                                 "strikes and kicks", "exercises",   "floor work", "other"};
  return kinds;
}

std::string database_of(const std::string& group) { return starts_with(group, "cmu") ? "cmu" : group; }

std::string subject_of(const std::string& group, const std::string& stem) {
  const std::vector<std::string> p = split_underscores(stem);
  if (p.size() >= 3 && p[0] == "HDM") return "hdm05 " + p[1];
  if (starts_with(stem, "dataset-") && p.size() >= 2) return "bandai";
  if (p.size() >= 2 && is_number(p[0]) && is_number(p[1]) && p[0].size() <= 6)
    return "cmu " + std::string(p[0].size() < 2 ? "0" : "") + p[0];
  if (database_of(group) == "cmu" && p.size() >= 2 && is_number(p[1])) return "cmu " + p[0];
  return group;
}

std::string action_of(const std::string& group, const std::string& stem) {
  const std::vector<std::string> p = split_underscores(stem);
  if (p.size() >= 3 && p[0] == "HDM") return p[2];
  if (starts_with(stem, "dataset-") && p.size() >= 2) return p[1];
  if (database_of(group) == "cmu" && p.size() >= 2 && !is_number(p[0]) && is_number(p[1])) return p[0];
  return "";
}

std::string kind_of(const std::string& action, const MotionClip& m) {
  if (const char* k = kind_of_action(action)) return k;
  if (m.frames < 2 || m.trans.size() < size_t(m.frames) * 3 || !(m.fps > 0)) return "other";
  std::vector<float> height(m.frames);
  double path = 0;
  for (uint32_t t = 0; t < m.frames; ++t) {
    height[t] = m.trans[t * 3 + 1];
    if (t > 0) path += std::hypot(m.trans[t * 3] - m.trans[t * 3 - 3], m.trans[t * 3 + 2] - m.trans[t * 3 - 1]);
  }
  std::vector<float> sorted = height;
  std::sort(sorted.begin(), sorted.end());
  const float median = sorted[sorted.size() / 2], high = sorted[std::min(sorted.size() - 1, sorted.size() * 98 / 100)];
  // [CHOICE] 15 cm of flight over the median root height is more than a run's bounce (about 5-8 cm);
  // 0.5 m/s is a slow walk's pace.
  if (high - median > 0.15f) return "jumps and hops";
  if (path / ((m.frames - 1) / m.fps) > 0.5) return "walks and runs";
  return "other";
}

std::vector<double> balanced_weights(const std::vector<WeightedClip>& clips) {
  std::map<std::string, double> db_minutes;
  std::map<std::pair<std::string, std::string>, double> cell_minutes;
  for (const WeightedClip& c : clips) {
    db_minutes[c.database] += c.minutes;
    cell_minutes[{c.database, c.kind}] += c.minutes;
  }
  double db_total = 0;
  for (const auto& [db, minutes] : db_minutes) db_total += std::sqrt(minutes);
  std::map<std::string, double> kinds_total;  // per database: the sum of its kinds' square roots
  for (const auto& [cell, minutes] : cell_minutes) kinds_total[cell.first] += std::sqrt(minutes);
  std::vector<double> w(clips.size(), 0.0);
  for (size_t i = 0; i < clips.size(); ++i) {
    const WeightedClip& c = clips[i];
    const double cell = cell_minutes[{c.database, c.kind}];
    if (!(cell > 0) || !(db_total > 0)) continue;
    w[i] = std::sqrt(db_minutes[c.database]) / db_total * std::sqrt(cell) / kinds_total[c.database] * c.minutes / cell;
  }
  return w;
}

}  // namespace vmp
