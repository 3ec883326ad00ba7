// SPDX-License-Identifier: MIT
// A software mesh renderer (OpenCV, no display needed): flat-shaded triangles drawn back to front
// from a fixed camera looking along -z at the body, so that any motion can be looked at.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace vmp {

struct RenderOptions {
  int width = 512, height = 512;
  float view_height_m = 2.0f;      // metres of the scene that fit the image height
  float center_x = 0, center_y = 0.86f;  // scene point at the image centre
  float yaw_deg = 20;              // turn the body about the vertical axis for a 3/4 view
};

// verts [V, 3] (metres, y up); faces [F, 3]. Returns BGR pixels, row-major, width*height*3.
std::vector<uint8_t> render_mesh(const float* verts, size_t vertex_count, const std::vector<uint32_t>& faces,
                                 const RenderOptions& options);
// Writes a PNG (through a temporary file and a rename).
void write_png(const std::string& path, const std::vector<uint8_t>& bgr, int width, int height);

}  // namespace vmp
