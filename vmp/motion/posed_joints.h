// SPDX-License-Identifier: MIT
// Forward kinematics on the host for the fits that pose a decoded motion many times a step (the fit to
// BlazePose's image points, the prior's latent fit to a motion): the rest joints as a linear function of the
// shape, and one frame of features posed into each bone's rotation and where its joint lands.
#pragma once
#include <cstdint>
#include <vector>

#include "vmp/body/body_model.h"
#include "vmp/math/geometry.h"

namespace vmp {

// The body's rest joints as a linear function of its shape: J(betas) = J0 + sum_k betas[k] dirs[k].
struct RestJoints {
  std::vector<float> base;                // [24 * 3]
  std::vector<std::vector<float>> dirs;   // [betas][24 * 3]
  std::vector<int32_t> parents;
};
RestJoints rest_joints_linear(const BodyModel& body, uint32_t betas = 10);

// One frame of features (157 floats: translation, 24 x 6D, betas) posed without translation, the shape its
// own betas: J the shaped rest joints [24 * 3], G each bone's rotation, X where its joint lands.
void pose_bones(const RestJoints& rest, const float* motion, double J[72], geo::Mat G[24], geo::Vec X[24]);

}  // namespace vmp
