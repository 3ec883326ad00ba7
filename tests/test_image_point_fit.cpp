// SPDX-License-Identifier: MIT
// The landmark lifter's windows fitted to BlazePose's image points (vmp/capture/image_point_fit.h): the
// fitted window against the PyTorch reference (fit_landmarks.gauss_newton_fit), with and without the mirror
// image, along the model's fit directions and along every latent axis, and the fit bringing the body's points
// closer to the image points it was given.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/safetensors.h"
#include "tests/kernel_check.h"
#include "tests/torch_golden.h"
#include "vmp/body/synthetic_body.h"
#include "vmp/capture/capture_detail.h"
#include "vmp/capture/image_point_fit.h"
#include "vmp/landmarks/landmark_features.h"
#include "vmp/model/model_folder.h"
#include "vmp/motion/clips.h"

namespace {

constexpr uint32_t kWidth = vmp::capture_detail::kWidth;

class ImagePointFit : public vmp_test::DeviceTest {};

// Mean distance (box units) between the body points 11-32 of window rows [T, kWidth] (camera-frame motion,
// then the camera) and the image points of the features, weighted by visibility.
double image_point_distance(const vmp::RestJoints& rest, const std::vector<float>& rows, const std::vector<float>& features,
                            uint32_t T) {
  constexpr uint32_t F = vmp::landmarks::kBodyLandmarks * vmp::landmarks::kLandmarkFeatures;
  double sum = 0, weight = 0;
  for (uint32_t t = 0; t < T; ++t) {
    double points[22 * 3], pelvis[3];
    const float* row = &rows[size_t(t) * kWidth];
    vmp::landmarks_on_body(rest, row, 11, 22, points, pelvis);
    const float* cam = row + vmp::kMotionFeatures;
    for (uint32_t k = 0; k < 22; ++k) {
      const float* q = &features[size_t(t) * F + (11 + k) * vmp::landmarks::kLandmarkFeatures];
      const double ex = cam[0] * (points[3 * k] + cam[1]) - q[0], ey = cam[0] * (points[3 * k + 1] + cam[2]) - q[1];
      sum += q[5] * std::sqrt(ex * ex + ey * ey);
      weight += q[5];
    }
  }
  return sum / weight;
}

TEST_F(ImagePointFit, FittedWindowMatchesTheReferenceAndComesCloserToTheImagePoints) {
  const std::string folder = vmp::shipped_capture_folder();
  ASSERT_FALSE(folder.empty()) << "no shipped capture model (vmp/data/capture)";
  // The reference poses the model's own body: the synthetic stand-in (the folder has none).
  const std::string body_path = testing::TempDir() + "/vmp_fit_body.safetensors";
  vmp::write_body_model(body_path, vmp::make_synthetic_body());
  VMP_TORCH_GOLDEN(path, "capture_window_fit", folder + " 4 " + body_path);
  engine::SafetensorsFile golden(path);
  const std::vector<float> features = golden.read_f32("features");
  const uint32_t T = uint32_t(golden.info("features").shape.at(0));
  std::unique_ptr<vmp::Model> model = vmp::open_model(dev(), folder, "", "", nullptr);
  ASSERT_NE(model->body(), nullptr);
  const vmp::RestJoints rest = vmp::rest_joints_linear(*model->body());
  // The shipped folder's fit directions (fewer than the latent's axes: the fit's cheap form), then every axis.
  EXPECT_FALSE(model->fit_directions().empty()) << folder << " has no fit_directions.safetensors";
  EXPECT_LT(model->fit_directions().size(), size_t(model->motion_config().d_model) * model->motion_config().d_model);
  for (const char* form : {"rows", "rows_mirror_average", "rows_every_axis"}) {
    const bool mirror = form == std::string("rows_mirror_average");
    vmp::ImagePointFitOptions fit;
    fit.iterations = 2;
    fit.every_axis = form == std::string("rows_every_axis");
    vmp::geo::Vec up(0.0), up_lifted(0.0);
    const std::vector<float> rows = vmp::capture_detail::capture_window(*model, features, T, T, up, mirror, &fit);
    const std::vector<float> lifted = vmp::capture_detail::capture_window(*model, features, T, T, up_lifted, mirror);
    const std::vector<float> want = golden.read_f32(form);
    // The betas (columns 147-156) left out, as in test_capture_mirror: the engine's generator gives each clip
    // the mean of its frames' betas, the reference each frame its own (the fit poses with the mean in both).
    std::vector<float> got_cols, want_cols;
    for (uint32_t t = 0; t < T; ++t)
      for (uint32_t k = 0; k < kWidth; ++k)
        if (k < 147 || k >= vmp::kMotionFeatures) {
          got_cols.push_back(rows[t * kWidth + k]);
          want_cols.push_back(want[t * kWidth + k]);
        }
    // Looser than the model stages' 1e-3: the latent's Jacobian is a forward difference of the generator,
    // whose float32 differences from PyTorch's, over the step, come back in each Gauss-Newton step.
    vmp_test::Tol tol = vmp_test::model_tolerance();
    tol.abs = tol.rel = 3e-3, tol.nmse = 1e-6;
    EXPECT_TRUE(vmp_test::compare(got_cols, want_cols, tol, form));
    const double before = image_point_distance(rest, lifted, features, T), after = image_point_distance(rest, rows, features, T);
    EXPECT_LT(after, 0.8 * before) << form << ": " << before << " -> " << after;
  }
  std::remove(path.c_str());
  std::remove(body_path.c_str());
}

}  // namespace
