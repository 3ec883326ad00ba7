// SPDX-License-Identifier: MIT
// Labelled synthetic video for training and testing the video encoder (stage II) without a dataset:
// the body driven by a motion, drawn from a chosen viewpoint into person-centred square crops (the
// view a person tracker gives the encoder), with the labels a real dataset has: 2-D keypoints, the
// SMPL parameters in the camera's frame, and the true weak-perspective camera.
//
// Camera convention (docs/MODEL.md §6.5, SPIN/HMR): camera frame x right, y down, z away from the
// camera, C = Rx(180 deg) V from the world (y up), with the view V = Rz(roll) Rx(pitch) Ry(yaw). The
// crop is centred on the pelvis (plus the box jitter o, view frame metres). Orthographic, the joints
// X (camera frame, without root translation) land at s (X + [cx, cy]) in crop coordinates [-1, 1],
// with s = 2 / view_height and [cx, cy] = -(the rest pelvis) - (o_x, -o_y), where the pelvis of a body
// posed (as the model does) without translation always is; that weak-perspective camera is the `cam`
// label. With a pinhole camera (camera_distance_m > 0) the pictures and joints_2d are in perspective
// and `cam` is the weak-perspective camera at the pelvis's depth.
#pragma once
#include <cstdint>
#include <vector>

#include "vmp/capture/head_marks.h"
#include "vmp/capture/scene_random.h"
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

// What a randomised look paints on the body: its faces' clothing parts and the marks of a face.
struct BodyDressing {
  std::vector<uint8_t> face_parts;  // clothing_parts()
  HeadMarks head;
};
BodyDressing dress_body(const BodyModel& body);

struct SyntheticViewOptions {
  SceneCamera camera;               // yaw, pitch, roll, zoom, lens, box jitter (vmp/capture/scene_random.h)
  uint32_t size = 64;               // crop side, pixels
  const SceneLook* look = nullptr;  // background, colours, light, occluders; null: the plain look
  // dress_body() of the model's body, made once by callers that draw many views; null: made here.
  const BodyDressing* dressing = nullptr;
};

// m: the frames to draw (any rate), posed with its betas. `model` needs a body with faces.
SyntheticView render_view(Model& model, const MotionClip& m, const SyntheticViewOptions& o);

}  // namespace vmp
