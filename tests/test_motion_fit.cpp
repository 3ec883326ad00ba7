// SPDX-License-Identifier: MIT
// The prior's latent fitted to a motion (vmp/model/motion_fit.h): a step of the fit against the PyTorch
// reference (fit_motion.gauss_newton_motion_fit) along the shipped prior's fit directions and along every axis,
// and two steps sharing one Jacobian (Broyden's update); every step lowering the objective, the fit bringing a
// motion back towards the latent that made it, and its errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "engine/error.h"
#include "engine/safetensors.h"
#include "tests/kernel_check.h"
#include "tests/torch_golden.h"
#include "vmp/body/synthetic_body.h"
#include "vmp/model/model_folder.h"
#include "vmp/model/motion_fit.h"
#include "vmp/model/random_weights.h"
#include "vmp/motion/clips.h"
#include "vmp/motion/posed_joints.h"

namespace {

class MotionFit : public vmp_test::DeviceTest {};

// Mean distance (m) between the joints of decoded windows and of the target, pelvis-aligned, posed without
// translation on the target's shape, over each window's real frames.
double joint_distance(vmp::Model& model, const std::vector<float>& z, const std::vector<float>& target, const vmp::Clips& c) {
  const std::vector<float> motion = model.decode(z, c);
  const vmp::RestJoints rest = vmp::rest_joints_linear(*model.body());
  double sum = 0;
  size_t count = 0;
  for (uint32_t b = 0; b < c.count; ++b)
    for (uint32_t t = 0; t < c.lengths[b]; ++t) {
      const size_t row = (size_t(b) * c.frames + t) * vmp::kMotionFeatures;
      std::vector<float> a(motion.begin() + long(row), motion.begin() + long(row + vmp::kMotionFeatures));
      std::copy(target.begin() + long(row + 147), target.begin() + long(row + 157), a.begin() + 147);
      double J[72];
      vmp::geo::Mat G[24], H[24];
      vmp::geo::Vec X[24], Y[24];
      vmp::pose_bones(rest, a.data(), J, G, X);
      vmp::pose_bones(rest, &target[row], J, H, Y);
      for (int j = 1; j < 24; ++j, ++count) sum += glm::length((X[j] - X[0]) - (Y[j] - Y[0]));
    }
  return sum / double(count);
}

TEST_F(MotionFit, FittedLatentsMatchTheReferenceAndComeCloserToTheMotion) {
  const std::string folder = vmp::shipped_prior_folder();
  ASSERT_FALSE(folder.empty()) << "no shipped prior (vmp/data/prior)";
  const std::string body_path = testing::TempDir() + "/vmp_motion_fit_body.safetensors";
  vmp::write_body_model(body_path, vmp::make_synthetic_body());
  const std::string clip = std::string(VMP_SOURCE_DIR) + "/vmp/data/walk_35_03.npz";
  VMP_TORCH_GOLDEN(path, "motion_window_fit", folder + " 3 " + body_path + " " + clip);
  engine::SafetensorsFile golden(path);
  const std::vector<float> target = golden.read_f32("target"), mu = golden.read_f32("mu");
  const std::vector<float> lengths = golden.read_f32("lengths");
  const uint32_t n = uint32_t(lengths.size()), W = uint32_t(target.size() / vmp::kMotionFeatures / n);
  const vmp::Clips clips{n, W, {uint32_t(lengths[0]), uint32_t(lengths[1])}};
  std::unique_ptr<vmp::Model> model = vmp::open_model(dev(), folder, "", "", nullptr);
  ASSERT_NE(model->body(), nullptr);
  // The shipped prior's fit directions (fewer than the latent's axes), then every axis. The objective's own
  // settings (vmp::MotionFitOptions' defaults) are the reference's.
  EXPECT_FALSE(model->fit_directions().empty()) << folder << " has no fit_directions.safetensors";
  EXPECT_LT(model->fit_directions().size(), size_t(model->motion_config().d_model) * model->motion_config().d_model);
  const std::vector<double> start = vmp::motion_fit_objective(*model, target, clips, mu);
  for (const char* form : {"fitted", "fitted_every_axis"}) {
    vmp::MotionFitOptions o;
    o.iterations = 1;
    o.every_axis = form == std::string("fitted_every_axis");
    std::vector<float> z = mu;
    vmp::fit_motion_latents(*model, target, clips, z, o);
    // One step against the reference, and the motions the two latents decode to, not the latents: the normal
    // equations are weakly conditioned along directions the generator hardly responds to, where float32
    // differences from PyTorch's generator, over the forward difference's step, move the latent without moving
    // the motion. (After a second step the two may part: where a trial step's objective is within float32 noise
    // of the current one, one side takes it and the other tries again more damped.)
    const std::vector<float> want_motion = model->decode(golden.read_f32(form), clips);
    const double apart = joint_distance(*model, z, want_motion, clips);
    EXPECT_LT(apart, 0.5e-3) << form << ": " << apart * 1000 << " mm from the reference's fit";
    // No step raises a window's objective (a step that would is not taken), and four lower it.
    const std::vector<double> one = vmp::motion_fit_objective(*model, target, clips, z, o);
    o.iterations = 4;
    std::vector<float> z4 = mu;
    vmp::fit_motion_latents(*model, target, clips, z4, o);
    const std::vector<double> four = vmp::motion_fit_objective(*model, target, clips, z4, o);
    for (uint32_t b = 0; b < n; ++b) {
      EXPECT_LE(one[b], start[b]) << form << " window " << b;
      EXPECT_LT(four[b], 0.95 * start[b]) << form << " window " << b;
    }
    std::printf("%s: objective %.5f / %.5f -> %.5f / %.5f (1 step) -> %.5f / %.5f (4 steps); %.3f mm from the "
                "reference's step\n", form, start[0], start[1], one[0], one[1], four[0], four[1], apart * 1000);
  }
  {
    // Two steps with the first's Jacobian carried into the second by Broyden's update (jacobian_every 2): the
    // second step is where the secant update acts, so a wrong update, or none, moves the result off the
    // reference's.
    vmp::MotionFitOptions o;
    o.iterations = 2;
    o.jacobian_every = 2;
    std::vector<float> z = mu;
    vmp::fit_motion_latents(*model, target, clips, z, o);
    const double apart = joint_distance(*model, z, model->decode(golden.read_f32("fitted_broyden"), clips), clips);
    EXPECT_LT(apart, 0.5e-3) << "Broyden: " << apart * 1000 << " mm from the reference's fit";
    const std::vector<double> two = vmp::motion_fit_objective(*model, target, clips, z, o);
    for (uint32_t b = 0; b < n; ++b) EXPECT_LE(two[b], start[b]) << "Broyden, window " << b;
    std::printf("Broyden: objective %.5f / %.5f -> %.5f / %.5f (2 steps, 1 Jacobian); %.3f mm from the reference\n",
                start[0], start[1], two[0], two[1], apart * 1000);
  }
  std::remove(path.c_str());
  std::remove(body_path.c_str());
}

// Without torch: a random-init model's own decoded motion, from a latent moved off the one that made it. The fit
// comes closer to it, never moves without iterations, and refuses mismatched inputs.
TEST_F(MotionFit, ComesBackTowardsTheLatentThatMadeTheMotion) {
  vmp::Model model(dev(), vmp::random_model("tiny"));
  const uint32_t d = model.motion_config().d_model, W = 13;
  const vmp::Clips clips{3, W, {13, 1, 7}};
  std::mt19937_64 rng(5);
  std::normal_distribution<float> normal(0.f, 1.f);
  std::vector<float> z_true(size_t(3) * d), z(z_true.size());
  for (float& v : z_true) v = normal(rng);
  for (size_t i = 0; i < z.size(); ++i) z[i] = z_true[i] + 0.5f * normal(rng);
  const std::vector<float> target = model.decode(z_true, clips);
  // The fits decode trials on a stage of one latent a window (Model::decode's batch): the clips asked for come
  // back as a decode of them alone would give them.
  EXPECT_EQ(model.decode(z_true, clips, 5), target);
  const double before = joint_distance(model, z, target, clips);
  std::vector<float> unchanged = z;
  vmp::MotionFitOptions none;
  none.iterations = 0;
  vmp::fit_motion_latents(model, target, clips, unchanged, none);
  EXPECT_EQ(unchanged, z);
  vmp::MotionFitOptions o;  // the random model has no fit directions: every axis
  vmp::fit_motion_latents(model, target, clips, z, o);
  const double after = joint_distance(model, z, target, clips);
  EXPECT_LT(after, 0.7 * before) << before * 1000 << " -> " << after * 1000 << " mm";
  // The steps after a Jacobian, on Broyden's update of it, come closer than the step on it alone.
  vmp::MotionFitOptions plain, secant;
  plain.iterations = 1;
  secant.iterations = 3, secant.jacobian_every = 3;
  std::vector<float> z_plain = unchanged, z_secant = unchanged;
  vmp::fit_motion_latents(model, target, clips, z_plain, plain);
  vmp::fit_motion_latents(model, target, clips, z_secant, secant);
  const std::vector<double> at_plain = vmp::motion_fit_objective(model, target, clips, z_plain, plain);
  const std::vector<double> at_secant = vmp::motion_fit_objective(model, target, clips, z_secant, secant);
  for (uint32_t b = 0; b < 3; ++b) {
    std::printf("window %u: objective %.5f after 1 step, %.5f after 3 on its Jacobian\n", b, at_plain[b], at_secant[b]);
    EXPECT_LT(at_secant[b], at_plain[b]) << "window " << b;
  }
  std::vector<float> short_target(target.begin(), target.end() - 1);
  EXPECT_THROW(vmp::fit_motion_latents(model, short_target, clips, z, o), engine::Error);
  const vmp::Clips too_long{3, W, {13, 14, 7}};
  EXPECT_THROW(vmp::fit_motion_latents(model, target, too_long, z, o), engine::Error);
}

}  // namespace
