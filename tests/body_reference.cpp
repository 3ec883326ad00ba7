// SPDX-License-Identifier: MIT
#include "body_reference.h"

#include <algorithm>

#include "kernels/smpl.h"
#include "vmp/math/rotations.h"
#include "vmp/motion/clips.h"

namespace vmp_test {

vmp::SyntheticBody* SyntheticWalkTest::body_ = nullptr;
vmp::MotionClip* SyntheticWalkTest::walk_ = nullptr;

void SyntheticWalkTest::SetUpTestSuite() {
  body_ = new vmp::SyntheticBody(vmp::make_synthetic_body());
  walk_ = new vmp::MotionClip(vmp::load_motion(std::string(VMP_SOURCE_DIR) + "/vmp/data/walk_131_01.npz", body_->model));
}

void SyntheticWalkTest::TearDownTestSuite() {
  delete body_;
  delete walk_;
  body_ = nullptr, walk_ = nullptr;
}

std::vector<float> reference_joints(const vmp::BodyModel& body, const vmp::MotionClip& m) {
  const kernels::SmplArrays& a = body.arrays;
  const uint32_t T = m.frames, ldb = (a.S + 3) / 4 * 4;  // smpl_ref's betas rows are padded to 4
  std::vector<float> R(size_t(T) * 24 * 9), betas(size_t(T) * ldb, 0.f), verts(size_t(T) * a.V * 3), joints(size_t(T) * 72);
  for (size_t i = 0; i < size_t(T) * 24; ++i) vmp::rot::axis_angle_to_matrix(&m.poses[3 * i], &R[9 * i]);
  for (uint32_t t = 0; t < T; ++t)
    for (size_t s = 0; s < std::min<size_t>(a.S, m.betas.size()); ++s) betas[size_t(t) * ldb + s] = m.betas[s];
  kernels::smpl_ref(a, T, R.data(), betas.data(), m.trans.data(), verts.data(), joints.data());
  return joints;
}

}  // namespace vmp_test
