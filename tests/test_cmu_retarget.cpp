// SPDX-License-Identifier: MIT
// Real motion capture (../shared/data/cmu, BVH) onto the synthetic SMPL body: parsing, forward
// kinematics, retargeting to SMPL rotations, the device SMPL layer, and a rendered walking frame
// (cmu_walk.png next to the test binary).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "engine/error.h"
#include "kernels/gemm.h"
#include "kernels/smpl.h"
#include "tests/kernel_check.h"
#include "tests/skip.h"
#include "vmp/body/synthetic_body.h"
#include "vmp/capture/render.h"
#include "vmp/io/bvh.h"
#include "vmp/math/rotations.h"
#include "vmp/motion/clips.h"
#include "vmp/motion/retarget.h"
#include "vmp/motion/rigs.h"
#include "vmp/motion/smpl_bvh.h"

#ifndef VMP_SOURCE_DIR
#define VMP_SOURCE_DIR "."
#endif

namespace {

std::string clip(const std::string& name) { return vmp_test::shared_data("cmu/" + name); }

TEST(Bvh, ParsesTheCmuClips) {
  for (auto [name, frames] : {std::pair<const char*, size_t>{"131_01_walk.bvh", 995}, {"131_02_walk.bvh", 1248}}) {
    const std::string path = clip(name);
    if (path.empty()) VMP_SKIP("shared-data", "../shared/data/cmu is not beside the checkout");
    const vmp::BvhMotion m = vmp::load_bvh(path);
    EXPECT_EQ(m.frames.size(), frames) << name;
    size_t joints = 0;
    for (const auto& j : m.joints) joints += !j.end_site;
    EXPECT_EQ(joints, 31u) << name;
    EXPECT_NEAR(m.frame_time, 1.0 / 120, 1e-4);
    // It is a walk: the hips travel more than a metre on the ground plane.
    const auto a = m.world_positions(0), b = m.world_positions(m.frames.size() - 1);
    EXPECT_GT(std::hypot(b[0][0] - a[0][0], b[0][2] - a[0][2]), 1.0) << name;
  }
}

TEST(Bvh, MalformedFilesAreClearErrors) {
  const std::string path = testing::TempDir() + "/vmp_bad.bvh";
  std::ofstream(path) << "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Qrotation\n}\nMOTION\n";
  try {
    vmp::load_bvh(path);
    ADD_FAILURE();
  } catch (const engine::Error& e) {
    EXPECT_NE(std::string(e.what()).find("vmp_bad.bvh:5: unknown channel Qrotation"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

// Found by fuzzing: a second CHANNELS line for one joint once made forward kinematics read past the frame.
TEST(Bvh, OneChannelsLinePerJoint) {
  const auto error_of = [](const std::string& text) -> std::string {
    std::istringstream in(text);
    try {
      vmp::parse_bvh(in, "x.bvh");
    } catch (const engine::Error& e) {
      return e.what();
    }
    return "";
  };
  const std::string head = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n";
  EXPECT_NE(error_of(head + "CHANNELS 3 Xrotation Yrotation Zrotation\n}\nMOTION\n1 2 3 4 5 6\n")
                .find("x.bvh:6: a second CHANNELS line for joint a"), std::string::npos);
  EXPECT_NE(error_of(head + "End Site\n{\nOFFSET 0 1 0\nCHANNELS 1 Xrotation\n}\n}\nMOTION\n1 2 3 4\n")
                .find("x.bvh:9: an End Site has no channels"), std::string::npos);
  EXPECT_EQ(error_of(head + "}\nMOTION\nFrames: 1\nFrame Time: 0.04\n1 2 3\n"), "");
}

// Whole clips retargeted stay as smooth as the capture: no joint flips between frames (CMU's collars
// have zero length, which once left the upper spine's turn about the neck undetermined).
TEST(Bvh, RetargetedClipsHaveNoFlips) {
  const vmp::SyntheticBody body = vmp::make_synthetic_body();
  for (const char* name : {"131_01_walk.bvh", "131_02_walk.bvh"}) {
    const std::string path = clip(name);
    if (path.empty()) VMP_SKIP("shared-data", "../shared/data/cmu is not beside the checkout");
    const vmp::MotionClip m = vmp::resample(vmp::load_motion(path, body.model), 25);
    // Forward kinematics through the SMPL BVH writer and our reader (CPU only).
    const std::string bvh = testing::TempDir() + "/vmp_retarget_flips.bvh";
    vmp::write_smpl_bvh(bvh, m, body.rest_joints, body.model.arrays.parents);
    const vmp::BvhMotion b = vmp::load_bvh(bvh);
    std::remove(bvh.c_str());
    double worst = 0;
    for (size_t t = 1; t + 1 < b.frames.size(); ++t) {
      const auto p0 = b.world_positions(t - 1), p1 = b.world_positions(t), p2 = b.world_positions(t + 1);
      for (const char* joint : {"left_collar", "right_collar", "head", "left_wrist", "right_wrist"}) {
        const int j = b.find(joint), r = b.find("pelvis");
        double a2 = 0;
        for (int k = 0; k < 3; ++k) {
          const double a = (p0[j][k] - p0[r][k]) - 2 * (p1[j][k] - p1[r][k]) + (p2[j][k] - p2[r][k]);
          a2 += a * a;
        }
        worst = std::max(worst, std::sqrt(a2));
      }
    }
    EXPECT_LT(worst, 0.15) << name << ": a joint jumps " << worst << " m/frame^2 at 25 fps";
  }
}

class CmuRetargetTest : public vmp_test::DeviceTest {};

TEST_F(CmuRetargetTest, WalkingFrameDrivesTheSyntheticBody) {
  const std::string path = clip("131_01_walk.bvh");
  if (path.empty()) VMP_SKIP("shared-data", "../shared/data/cmu is not beside the checkout");
  const vmp::BvhMotion m = vmp::load_bvh(path);
  const vmp::SyntheticBody body = vmp::make_synthetic_body();
  const size_t frame = 500;  // mid-stride
  const auto posed = vmp::rig_positions_as_smpl(m, vmp::recognise_rig(m, path), frame);
  const vmp::SmplPose pose = vmp::retarget_to_smpl(posed, body.rest_joints, body.model.arrays.parents);
  std::vector<float> d6(24 * 6);
  for (int j = 0; j < 24; ++j) vmp::rot::matrix_to_rot6d(&pose.rotmats[9 * j], &d6[6 * j]);
  kernels::Gemm gemm(dev());
  kernels::SmplLayer layer(dev(), gemm, body.model.arrays, 1, body.J_regressor_lsp14);
  vmp_test::DeviceTensor rot(d6), betas(std::vector<float>(12, 0.f)),
      trans(std::vector<float>(pose.trans.begin(), pose.trans.end()));
  engine::Stream s(dev());
  layer.record(s, 1, kernels::RotationInput::rot6d, rot.binding(), betas.binding(), trans.binding());
  s.submit_and_wait();
  std::vector<float> joints(72), verts(6890 * 3);
  dev().download(layer.joints(), 0, joints.data(), joints.size() * 4);
  dev().download(layer.vertices(), 0, verts.data(), verts.size() * 4);
  // The pelvis lands on the clip's hips, and every one-child bone points where the clip's does.
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(joints[k], posed[0][k], 1e-4);
  const int bones[][2] = {{1, 4}, {4, 7}, {2, 5}, {5, 8}, {16, 18}, {18, 20}, {17, 19}, {19, 21}, {12, 15}};
  for (auto& b : bones) {
    double ds[3], dc[3], ns = 0, nc = 0, d = 0;
    for (int k = 0; k < 3; ++k) {
      ds[k] = joints[3 * b[1] + k] - joints[3 * b[0] + k];
      dc[k] = posed[b[1]][k] - posed[b[0]][k];
      ns += ds[k] * ds[k], nc += dc[k] * dc[k], d += ds[k] * dc[k];
    }
    const double angle = std::acos(std::clamp(d / std::sqrt(ns * nc), -1.0, 1.0)) * 180 / M_PI;
    EXPECT_LT(angle, 1.0) << "bone " << b[0] << "->" << b[1];
  }
  // The 14 LSP evaluation joints, regressed from the skinned mesh, agree with the CPU regression.
  ASSERT_EQ(layer.extra_joint_count(), 14u);
  std::vector<float> lsp(14 * 3);
  dev().download(*layer.extra_joints(), 0, lsp.data(), lsp.size() * 4);
  for (int e = 0; e < 14; ++e)
    for (int k = 0; k < 3; ++k) {
      double want = 0;
      for (int v = 0; v < 6890; ++v) want += double(body.J_regressor_lsp14[e * 6890 + v]) * verts[3 * v + k];
      EXPECT_NEAR(lsp[3 * e + k], want, 1e-5) << "LSP joint " << e;
    }
  // LSP joint 2 is the right hip ring, 12 the neck: they sit on the posed skeleton's joints.
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(lsp[3 * 2 + k], joints[3 * 2 + k], 1e-4);
    EXPECT_NEAR(lsp[3 * 12 + k], joints[3 * 12 + k], 2e-2);  // the neck ring also moves with the head and collars
  }
  vmp::RenderOptions o;
  o.center_x = joints[0];
  o.yaw_deg = 0;
  // Look at the walker from its side: turn the view so that the walking direction is across the image.
  const auto a = m.world_positions(0), e = m.world_positions(m.frames.size() - 1);
  o.yaw_deg = float(std::atan2(e[0][2] - a[0][2], e[0][0] - a[0][0]) * 180 / M_PI);
  std::vector<float> centred = verts;  // centre the body in x/z about its pelvis
  for (size_t v = 0; v < 6890; ++v) {
    centred[3 * v] -= joints[0];
    centred[3 * v + 2] -= joints[2];
  }
  o.center_x = 0;
  const auto img = vmp::render_mesh(centred.data(), 6890, body.model.faces, o);
  vmp::write_png("cmu_walk.png", img, o.width, o.height);
}

}  // namespace
