// SPDX-License-Identifier: MIT
// Pictures of motions for reports: a grid with one motion per row and evenly spaced frames across it,
// each body rendered with render_mesh, centred on its pelvis, with an optional label per row.
#pragma once
#include <string>
#include <vector>

#include "vmp/io/motion_clip.h"
#include "vmp/model/model.h"

namespace vmp {

struct MotionGridOptions {
  int columns = 6;      // frames shown per motion, first to last
  int cell = 160;       // pixels per cell (square)
  float yaw_deg = 30;   // the camera's turn about the vertical
};

// Writes the grid as a PNG. `model` needs a body (it poses the frames); labels: empty, or one per motion.
void write_motion_grid(const std::string& path, Model& model, const std::vector<MotionClip>& motions,
                       const std::vector<std::string>& labels, const MotionGridOptions& options);

}  // namespace vmp
