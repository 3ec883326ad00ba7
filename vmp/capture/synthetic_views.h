// SPDX-License-Identifier: MIT
// Labelled synthetic video for training and testing the video encoder (stage II) without a dataset:
// the body driven by a motion, drawn from a chosen viewpoint into person-centred square crops (the
// view a person tracker gives the encoder), with the labels a real dataset has: 2-D keypoints, the
// SMPL parameters in the camera's frame, and the true weak-perspective camera.
//
// Camera convention (docs/MODEL.md §6.5, SPIN/HMR): camera frame x right, y down, z away from the
// camera, C = Rx(180 deg) Ry(yaw) from the world (y up). The crop is orthographic and centred on the
// pelvis, so the joints X (camera frame, without root translation) land at s (X + [cx, cy]) in crop
// coordinates [-1, 1], with s = 2 / view_height and [cx, cy] = -(the rest pelvis), where the pelvis of
// a body posed (as the model does) without translation always is.
#pragma once
#include <cstdint>
#include <vector>

#include "vmp/io/motion_clip.h"
#include "vmp/model/model.h"

namespace vmp {

struct SyntheticView {
  uint32_t frames = 0, size = 0;
  std::vector<uint8_t> images;   // [T, size, size, 3] BGR
  std::vector<float> joints_2d;  // [T, 24, 2] crop coordinates [-1, 1] (x right, y down)
  std::vector<float> cam;        // [T, 3] the true [s, cx, cy]
  MotionClip motion;             // in the camera frame: root rotation C R0, translation C trans
};

struct ViewOptions {
  float yaw_deg = 0;           // the camera's turn about the vertical
  float view_height_m = 2.2f;  // metres across the crop
  uint32_t size = 64;          // crop side, pixels
};

// m: the frames to draw (any rate). `model` needs a body with faces.
SyntheticView render_view(Model& model, const MotionClip& m, const ViewOptions& o);

}  // namespace vmp
