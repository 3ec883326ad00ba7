// SPDX-License-Identifier: MIT
// Person boxes given by the user instead of the detector: a JSON list with one entry per frame,
// [x, y, w, h] in pixels or null where there is no person; or {"boxes": that list}.
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace vmp {

struct Box {
  float x = 0, y = 0, w = 0, h = 0;  // pixels, top-left corner and size
};

// Intersection over union of two boxes (0 when they do not touch or both are empty).
float iou(const Box& a, const Box& b);

// Throws engine::Error naming the file and the entry; `frames` is how many entries there must be.
std::vector<std::optional<Box>> load_boxes_json(const std::string& path, size_t frames);
// The same on the file's text; `what` names it in errors.
std::vector<std::optional<Box>> parse_boxes_json(const std::string& text, const std::string& what, size_t frames);

}  // namespace vmp
