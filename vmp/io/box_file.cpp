// SPDX-License-Identifier: MIT
#include "vmp/io/box_file.h"

#include <algorithm>
#include <cmath>

#include "engine/error.h"
#include "vmp/io/json_file.h"

namespace vmp {

float iou(const Box& a, const Box& b) {
  const float x0 = std::max(a.x, b.x), y0 = std::max(a.y, b.y);
  const float x1 = std::min(a.x + a.w, b.x + b.w), y1 = std::min(a.y + a.h, b.y + b.h);
  const float inter = std::max(0.f, x1 - x0) * std::max(0.f, y1 - y0);
  const float uni = a.w * a.h + b.w * b.h - inter;
  return uni > 0 ? inter / uni : 0.f;
}

std::vector<std::optional<Box>> load_boxes_json(const std::string& path, size_t frames) {
  return parse_boxes_json(read_text_file(path, "the box file '" + path + "'"), path, frames);
}

std::vector<std::optional<Box>> parse_boxes_json(const std::string& text, const std::string& path, size_t frames) {
  nlohmann::json j = parse_json(text, "box file '" + path + "'");
  if (j.is_object() && j.contains("boxes")) j = j["boxes"];
  if (!j.is_array()) VMP_FAIL("box file '" + path + "' must hold a list of [x, y, w, h] or null, one per frame");
  if (j.size() != frames)
    VMP_FAIL("box file '" + path + "' has " + std::to_string(j.size()) + " entries, the video " + std::to_string(frames) + " frames");
  std::vector<std::optional<Box>> out;
  for (size_t i = 0; i < j.size(); ++i) {
    const auto& e = j[i];
    if (e.is_null()) {
      out.emplace_back();
      continue;
    }
    if (!e.is_array() || e.size() != 4 || !std::all_of(e.begin(), e.end(), [](const auto& x) { return x.is_number(); }))
      VMP_FAIL("box file '" + path + "': entry " + std::to_string(i) + " must be [x, y, w, h] or null");
    const Box b{e[0].get<float>(), e[1].get<float>(), e[2].get<float>(), e[3].get<float>()};
    if (!(b.w > 0 && b.h > 0) || !std::isfinite(b.x) || !std::isfinite(b.y) || !std::isfinite(b.w) || !std::isfinite(b.h))
      VMP_FAIL("box file '" + path + "': entry " + std::to_string(i) + " needs a positive, finite width and height");
    out.push_back(b);
  }
  return out;
}

}  // namespace vmp
