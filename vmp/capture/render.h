// SPDX-License-Identifier: MIT
// A software mesh renderer (OpenCV, no display needed): flat-shaded triangles drawn back to front
// from a camera looking along -z at the body, so that any motion can be looked at; orthographic by
// default, or a pinhole camera at a distance. The look (background, colours per body part, light)
// can be set, as the synthetic training views randomise it.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace vmp {

// A flat mark painted on the mesh after it is drawn (a face's eyes and mouth, vmp/capture/head_marks.h):
// its outline in the frame of the mesh's vertices, the surface's outward direction there, and the
// clothing part whose colour it takes.
struct RenderMark {
  std::vector<std::array<float, 3>> outline;
  std::array<float, 3> outward{};
  uint8_t part = 0;
};

struct RenderOptions {
  int width = 512, height = 512;
  float view_height_m = 2.0f;      // metres of the scene that fit the image height (at the centre's depth)
  float center_x = 0, center_y = 0.86f, center_z = 0;  // scene point at the image centre (and the pinhole's aim)
  float yaw_deg = 20;              // turn the body about the vertical axis for a 3/4 view
  // 0: orthographic. Else a pinhole camera this far from the centre (along +z, looking along -z),
  // its field of view such that view_height_m fits the image height at the centre's depth.
  float camera_distance_m = 0;
  std::vector<uint8_t> background;  // width x height x 3 BGR behind the body; empty: plain (245, 240, 235)
  // A face's colour is part_colours[part] * shade + colour_floor (BGR), with shade = ambient +
  // (1 - ambient) |n . light| (two-sided: the tube folds back on itself); face_parts gives each face's
  // part (empty: every face part 0).
  std::vector<uint8_t> face_parts;
  std::vector<std::array<float, 3>> part_colours{{120, 150, 200}};
  std::array<float, 3> colour_floor{40, 40, 30};
  std::array<float, 3> light{-0.4f, 0.6f, 0.7f};  // towards the light, in the view (normalised when used)
  float ambient = 0.25f;
  // Marks, drawn where they face the camera and only over pixels whose nearest face has mark_surface
  // set (one flag per face): what stands in front of the head hides them, as it would a face.
  std::vector<RenderMark> marks;
  std::vector<uint8_t> mark_surface;
};

// Where render_mesh puts a scene point (already turned by yaw_deg, relative to the centre): image
// pixels, x right, y down.
std::array<double, 2> project_to_image(const std::array<double, 3>& q, const RenderOptions& options);

// verts [V, 3] (metres, y up); faces [F, 3]. Returns BGR pixels, row-major, width*height*3.
std::vector<uint8_t> render_mesh(const float* verts, size_t vertex_count, const std::vector<uint32_t>& faces,
                                 const RenderOptions& options);
// Writes a PNG (through a temporary file and a rename).
void write_png(const std::string& path, const std::vector<uint8_t>& bgr, int width, int height);

}  // namespace vmp
