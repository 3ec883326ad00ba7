// SPDX-License-Identifier: MIT
// What the landmark lifter (video encoder kind "landmarks") reads of a frame's BlazePose pose: per landmark
// u, v (its image point in the person's box, [-1, 1] across the box, x right, y down), the world point
// (metres, hip-centred, the camera's axes) and the visibility. The box is the square about the 33 points'
// bounding box, `context` times its longer side: vmp/reference/model.py landmark_box, so that training and
// capture normalise alike.
#pragma once
#include <array>

#include "vmp/landmarks/pose_tracker.h"

namespace vmp::landmarks {

constexpr uint32_t kLandmarkFeatures = 6;
constexpr float kLandmarkBoxContext = 1.2f;

struct LandmarkBox {
  float cx = 0, cy = 0, side = 1;  // frame pixels
};

LandmarkBox landmark_box(const FramePose& pose, float context = kLandmarkBoxContext);

// features: kBodyLandmarks * 6 floats in model.py landmark_features' order.
void landmark_features(const FramePose& pose, const LandmarkBox& box, float* features);

}  // namespace vmp::landmarks
