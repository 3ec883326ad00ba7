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

// BlazePose's landmark that is `j`'s mirror image (left <-> right; the nose is its own).
uint32_t mirror_landmark(uint32_t j);

// One frame's features (kBodyLandmarks * 6 floats) as the frame flipped left-right gives them: left and
// right landmarks swapped, u and the world point's x negated (the flipped points' box is the flipped
// box, so u maps exactly). vmp/reference/train_landmarks.py mirrored_features. `features` and
// `mirrored` must not overlap.
void mirror_landmark_features(const float* features, float* mirrored);

}  // namespace vmp::landmarks
