// SPDX-License-Identifier: MIT
#include "vmp/capture/motion_pictures.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>

#include "engine/error.h"
#include "vmp/capture/render.h"
#include "vmp/motion/clips.h"

namespace vmp {

void write_motion_grid(const std::string& path, Model& model, const std::vector<MotionClip>& motions,
                       const std::vector<std::string>& labels, const MotionGridOptions& o) {
  if (!model.body()) VMP_FAIL("write_motion_grid: the model has no body");
  if (motions.empty()) VMP_FAIL("write_motion_grid: no motions");
  if (!labels.empty() && labels.size() != motions.size()) VMP_FAIL("write_motion_grid: one label per motion, or none");
  if (o.columns < 1 || o.cell < 16) VMP_FAIL("write_motion_grid: at least one column of 16 pixels");
  const int label_h = labels.empty() ? 0 : 18;
  const int W = o.columns * o.cell, row_h = o.cell + label_h;
  cv::Mat grid(int(motions.size()) * row_h, W, CV_8UC3, cv::Scalar(245, 240, 235));
  const size_t V = model.body()->arrays.V;
  for (size_t r = 0; r < motions.size(); ++r) {
    const MotionClip& m = motions[r];
    if (m.frames == 0) VMP_FAIL("write_motion_grid: a motion has no frames");
    const std::vector<float> f = posing_features(m, 0, m.frames, true);
    std::vector<float> joints, verts;
    model.pose(f, m.frames, joints, verts);
    for (int c = 0; c < o.columns; ++c) {
      const uint32_t t = o.columns == 1 ? 0 : uint32_t((uint64_t(m.frames - 1) * c) / (o.columns - 1));
      // Centred on the pelvis across the ground (x and z: the camera's turn brings depth on screen).
      const float* pelvis = &joints[size_t(t) * 72];
      std::vector<float> frame(verts.begin() + size_t(t) * V * 3, verts.begin() + size_t(t + 1) * V * 3);
      for (size_t v = 0; v < V; ++v) frame[3 * v] -= pelvis[0], frame[3 * v + 2] -= pelvis[2];
      RenderOptions ro;
      ro.width = ro.height = o.cell;
      ro.view_height_m = 2.3f;
      ro.yaw_deg = o.yaw_deg;
      ro.center_x = 0;
      ro.center_y = pelvis[1];
      const std::vector<uint8_t> px = render_mesh(frame.data(), V, model.body()->faces, ro);
      const cv::Mat cell(o.cell, o.cell, CV_8UC3, const_cast<uint8_t*>(px.data()));
      cell.copyTo(grid(cv::Rect(c * o.cell, int(r) * row_h + label_h, o.cell, o.cell)));
    }
    if (!labels.empty())
      cv::putText(grid, labels[r], cv::Point(4, int(r) * row_h + 14), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(40, 40, 40),
                  1, cv::LINE_AA);
    cv::line(grid, cv::Point(0, int(r + 1) * row_h - 1), cv::Point(W - 1, int(r + 1) * row_h - 1), cv::Scalar(200, 200, 200));
  }
  write_png(path, std::vector<uint8_t>(grid.data, grid.data + grid.total() * 3), grid.cols, grid.rows);
}

}  // namespace vmp
