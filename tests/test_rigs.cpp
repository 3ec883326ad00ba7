// SPDX-License-Identifier: MIT
// The motion capture rigs of ../shared/data (vmp/motion/rigs.h) onto the synthetic SMPL body: each
// sample clip is recognised as its rig; the retargeted body's bones point where the source's world
// bones point; whole clips have no frame-to-frame flips; lengths come out in metres (a walk walks at
// walking speed, the pelvis at hip height); a picture per rig (rig_<name>.png beside the test
// binary). A user's JSON map gives what the built-in table gives, and a skeleton nothing maps is an
// error naming the joints. ASF/AMC's conventions by hand and against the same take's BVH. Then every
// motion file under ../shared/data converts.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/error.h"
#include "kernels/smpl.h"
#include "tests/kernel_check.h"
#include "tests/skip.h"
#include "vmp/body/synthetic_body.h"
#include "vmp/capture/render.h"
#include "vmp/io/asf_amc.h"
#include "vmp/io/bvh.h"
#include "vmp/math/rotations.h"
#include "vmp/motion/asf_motion.h"
#include "vmp/motion/clips.h"
#include "vmp/motion/rigs.h"
#include "vmp/motion/skinned_motion.h"
#include "vmp/motion/smpl_bvh.h"

namespace {

namespace fs = std::filesystem;
using vmp::geo::Vec;

struct RigClip {
  const char* rig;
  const char* file;  // in ../shared/data
  bool walk;         // travels at walking speed
};
// A clip per rig (the ASF-named CMU rig has only the two takes of subject 16, which stay in place).
const RigClip kClips[] = {{"cmu-3dsmax", "cmu/131_01_walk.bvh", true},
                          {"cmu-daz", "cmu-daz/02_01.bvh", true},
                          {"cmu-motionbuilder", "cmu-mb/02_01.bvh", true},
                          {"cmu-asf-names", "cmu-daz/16_01.bvh", false},
                          {"bandai-namco", "bandai/dataset-1/dataset-1_walk_normal_001.bvh", true}};

const vmp::BodyModel& body() {
  static const vmp::SyntheticBody b = vmp::make_synthetic_body();
  return b.model;
}

double angle_deg(const Vec& a, const Vec& b) {
  return std::acos(std::clamp(glm::dot(a, b) / (glm::length(a) * glm::length(b)), -1.0, 1.0)) * 180 / M_PI;
}

class Rigs : public testing::TestWithParam<RigClip> {};

TEST_P(Rigs, RetargetedBonesFollowTheSourceInMetresWithoutFlips) {
  const RigClip c = GetParam();
  const std::string path = vmp_test::shared_data(c.file);
  if (path.empty()) VMP_SKIP("shared-data", "../shared/data/" << c.file << " is not beside the checkout");
  const vmp::BvhMotion bvh = vmp::load_bvh(path);
  const vmp::RigMap& rig = vmp::recognise_rig(bvh, path);
  EXPECT_EQ(rig.name, c.rig);
  const vmp::MotionClip m = vmp::motion_from_bvh(bvh, body(), path);
  ASSERT_EQ(m.frames, bvh.frames.size());
  const std::vector<float> rest = vmp::rest_joints_of(body(), m.betas);
  const auto& parents = body().arrays.parents;
  const std::vector<float> posed = vmp::posed_joints(m, rest, parents.data());
  auto joint = [&](uint32_t t, int j) { return Vec(posed[(size_t(t) * 24 + j) * 3], posed[(size_t(t) * 24 + j) * 3 + 1], posed[(size_t(t) * 24 + j) * 3 + 2]); };

  // Bones with one child in SMPL whose two ends are two points of the rig: the retargeted bone must
  // point where the source's does, in every frame.
  std::vector<int> children(24, 0);
  for (int j = 1; j < 24; ++j) ++children[parents[j]];
  double worst = 0;
  int worst_bone = -1;
  size_t bones_checked = 0;
  for (uint32_t t = 0; t < m.frames; ++t) {
    const std::vector<Vec> src = vmp::rig_positions_as_smpl(bvh, rig, t);
    for (int j = 1; j < 24; ++j) {
      const int p = parents[j];
      if (children[p] != 1 || glm::distance(src[j], src[p]) < 1e-3) continue;
      const double a = angle_deg(joint(t, j) - joint(t, p), src[j] - src[p]);
      if (a > worst) worst = a, worst_bone = j;
      bones_checked += t == 0;
    }
    // The pelvis is the source's hips, in metres.
    if (t % 50 == 0) {
      EXPECT_LT(glm::distance(joint(t, 0), src[0]), 1e-4) << c.rig << " frame " << t;
    }
  }
  EXPECT_GE(bones_checked, 8u) << c.rig;
  EXPECT_LT(worst, 2.0) << c.rig << ": degrees between a retargeted bone and the source's (SMPL joint "
                        << (worst_bone >= 0 ? vmp::smpl_joint_names()[worst_bone] : "-") << ")";
  std::printf("%s: %zu one-child bones follow the source within %.3f degrees over %u frames\n", c.rig, bones_checked,
              worst, m.frames);

  // No flips: no joint's local rotation turns by more than 30 degrees from one frame to the next, or
  // 600 degrees a second where frames are further apart (a flip is a half turn; a knee swinging
  // straight at 30 fps turns 21 degrees a frame in the Bandai walk, and the Daz takes' first frames
  // blend from a T-pose at 26 degrees a frame, both in the source too).
  double jump = 0;
  int jump_joint = -1;
  uint32_t jump_frame = 0;
  for (uint32_t t = 1; t < m.frames; ++t)
    for (int j = 0; j < 24; ++j) {
      float a[9], b[9];
      vmp::rot::axis_angle_to_matrix(&m.poses[size_t(t - 1) * 72 + 3 * j], a);
      vmp::rot::axis_angle_to_matrix(&m.poses[size_t(t) * 72 + 3 * j], b);
      const glm::dmat3 d = glm::transpose(vmp::geo::from_rows(a)) * vmp::geo::from_rows(b);
      const double turn = std::acos(std::clamp((d[0][0] + d[1][1] + d[2][2] - 1) / 2, -1.0, 1.0)) * 180 / M_PI;
      if (turn > jump) jump = turn, jump_joint = j, jump_frame = t;
    }
  EXPECT_LT(jump, std::max(30.0, 600.0 / m.fps)) << c.rig << ": " << vmp::smpl_joint_names()[jump_joint] << " turns this many degrees from frame "
                        << jump_frame - 1 << " to " << jump_frame;

  // Metres: a walk covers ground at walking speed, with the pelvis at hip height.
  const Vec first = joint(0, 0), last = joint(m.frames - 1, 0);
  const double seconds = (m.frames - 1) / m.fps, speed = std::hypot(last.x - first.x, last.z - first.z) / seconds;
  double height = 0;
  for (uint32_t t = 0; t < m.frames; ++t) height += (joint(t, 0).y - std::min(joint(t, 10).y, joint(t, 11).y)) / m.frames;
  std::printf("%s: %.2f s at %.0f fps, the pelvis moves %.2f m/s on average, %.2f m above the lower toe; "
              "largest frame-to-frame joint turn %.1f degrees\n", c.rig, seconds, m.fps, speed, height, jump);
  if (c.walk) {
    EXPECT_GT(speed, 0.3) << c.rig;
    EXPECT_LT(speed, 2.5) << c.rig;
  }
  EXPECT_GT(height, 0.6) << c.rig;
  EXPECT_LT(height, 1.2) << c.rig;

  // A picture of the middle frame, seen from the side of the walk.
  const uint32_t mid = m.frames / 2;
  const auto& a = body().arrays;
  const uint32_t ldb = (a.S + 3) / 4 * 4;
  std::vector<float> R(24 * 9), betas(ldb, 0.f), verts(size_t(a.V) * 3), joints(72);
  for (int j = 0; j < 24; ++j) vmp::rot::axis_angle_to_matrix(&m.poses[size_t(mid) * 72 + 3 * j], &R[9 * j]);
  kernels::smpl_ref(a, 1, R.data(), betas.data(), &m.trans[size_t(mid) * 3], verts.data(), joints.data());
  for (size_t v = 0; v < a.V; ++v) {
    verts[3 * v] -= joints[0];
    verts[3 * v + 2] -= joints[2];
  }
  vmp::RenderOptions o;
  o.center_x = 0;
  o.center_y = joints[1] - 0.0f;
  o.yaw_deg = float(std::atan2(last.z - first.z, last.x - first.x) * 180 / M_PI);
  vmp::write_png(std::string("rig_") + c.rig + ".png", vmp::render_mesh(verts.data(), a.V, body().faces, o), o.width, o.height);
}

INSTANTIATE_TEST_SUITE_P(SharedData, Rigs, testing::ValuesIn(kClips),
                         [](const testing::TestParamInfo<RigClip>& i) {  // NOLINT
                           std::string n = i.param.rig;
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

// A skeleton written here: the Bandai rig's joint names, under another name for one joint.
std::string bandai_like_bvh(const std::string& rename_chest) {
  const char* names[] = {"Hips", "Spine", "Chest", "Neck", "Head"};
  std::string s = "HIERARCHY\nROOT Hips\n{\nOFFSET 0 90 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
  std::string close;
  for (int i = 1; i < 5; ++i) {
    s += std::string("JOINT ") + (i == 2 ? rename_chest : names[i]) + "\n{\nOFFSET 0 10 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n";
    close += "}\n";
  }
  s += "End Site\n{\nOFFSET 0 10 0\n}\n" + close;
  auto limb = [&](const char* a, const char* b, const char* c, const char* d, double x, double y) {
    return std::string("JOINT ") + a + "\n{\nOFFSET " + std::to_string(x) + " " + std::to_string(y) +
           " 0\nCHANNELS 3 Zrotation Xrotation Yrotation\nJOINT " + b + "\n{\nOFFSET 0 -40 0\nCHANNELS 3 Zrotation Xrotation Yrotation\nJOINT " +
           c + "\n{\nOFFSET 0 -40 0\nCHANNELS 3 Zrotation Xrotation Yrotation\nJOINT " + d +
           "\n{\nOFFSET 0 -5 10\nCHANNELS 3 Zrotation Xrotation Yrotation\nEnd Site\n{\nOFFSET 0 0 5\n}\n}\n}\n}\n}\n";
  };
  // Arms hang from the chest: shoulder, upper arm, lower arm, hand (Bandai's four arm joints).
  s.insert(s.find("JOINT Neck"), limb("Shoulder_L", "UpperArm_L", "LowerArm_L", "Hand_L", 5, 5) +
                                  limb("Shoulder_R", "UpperArm_R", "LowerArm_R", "Hand_R", -5, 5));
  s += limb("UpperLeg_L", "LowerLeg_L", "Foot_L", "Toes_L", 10, -5) + limb("UpperLeg_R", "LowerLeg_R", "Foot_R", "Toes_R", -10, -5);
  s += "}\nMOTION\nFrames: 2\nFrame Time: 0.0333333\n";
  size_t channels = 0;
  for (size_t at = 0; (at = s.find("CHANNELS ", at)) != std::string::npos; ++at) channels += s[at + 9] - '0';
  for (int f = 0; f < 2; ++f) {
    for (size_t k = 0; k < channels; ++k) s += (k == 1 ? "90" : k % 7 == 3 ? std::to_string(5 * f) : "0") + std::string(" ");
    s += "\n";
  }
  return s;
}

vmp::BvhMotion parse(const std::string& text) {
  std::istringstream in(text);
  return vmp::parse_bvh(in, "made.bvh");
}

using vmp_test::error_of;

TEST(RigMaps, AUsersMapGivesWhatTheBuiltInTableGives) {
  const vmp::BvhMotion bvh = parse(bandai_like_bvh("Chest"));
  const vmp::RigMap& built_in = vmp::recognise_rig(bvh, "made.bvh");
  EXPECT_EQ(built_in.name, "bandai-namco");
  nlohmann::json joints;
  for (int j = 0; j < 24; ++j) joints[vmp::smpl_joint_names()[j]] = built_in.joints[j];
  const vmp::RigMap user = vmp::parse_rig_map(nlohmann::json{{"name", "mine"}, {"metres_per_unit", 0.01}, {"joints", joints}}.dump(), "mine.json");
  const vmp::MotionClip a = vmp::motion_from_bvh(bvh, body(), "made.bvh"), b = vmp::motion_from_bvh(bvh, body(), "made.bvh", &user);
  EXPECT_EQ(a.poses, b.poses);
  EXPECT_EQ(a.trans, b.trans);
  EXPECT_NEAR(a.trans[1] + vmp::rest_joints_of(body())[1], 0.9, 1e-5) << "90 cm up is 0.9 m";
}

TEST(RigMaps, AnUnknownSkeletonNamesWhatItCannotPlace) {
  const vmp::BvhMotion bvh = parse(bandai_like_bvh("UpperChest"));
  const std::string e = error_of([&] { vmp::motion_from_bvh(bvh, body(), "made.bvh"); });
  EXPECT_NE(e.find("made.bvh: its skeleton is none of the rigs vmp knows"), std::string::npos) << e;
  EXPECT_NE(e.find("nearest is bandai-namco"), std::string::npos) << e;
  EXPECT_NE(e.find("spine2 (Chest), spine3 (Chest)"), std::string::npos) << e;
  EXPECT_NE(e.find("--rig map.json"), std::string::npos) << e;
  // Mapped by hand, it converts.
  nlohmann::json joints;
  const vmp::RigMap& bandai = vmp::known_rig("bandai-namco");
  for (int j = 0; j < 24; ++j) joints[vmp::smpl_joint_names()[j]] = bandai.joints[j] == "Chest" ? "UpperChest" : bandai.joints[j];
  const vmp::RigMap user = vmp::parse_rig_map(nlohmann::json{{"metres_per_unit", 0.01}, {"joints", joints}}.dump(), "mine.json");
  EXPECT_EQ(vmp::motion_from_bvh(bvh, body(), "made.bvh", &user).frames, 2u);
}

TEST(RigMaps, BadMapsAreClearErrors) {
  EXPECT_NE(error_of([] { vmp::parse_rig_map("{", "m.json"); }).find("m.json: not valid JSON"), std::string::npos);
  EXPECT_NE(error_of([] { vmp::parse_rig_map("[1]", "m.json"); }).find("a rig map is a JSON object"), std::string::npos);
  EXPECT_NE(error_of([] { vmp::parse_rig_map(R"({"joints": {"pelvis": "Hips"}})", "m.json"); })
                .find("gives no rig joint (a non-empty string) for left_hip, right_hip"), std::string::npos);
  EXPECT_NE(error_of([] { vmp::parse_rig_map(R"({"metres_per_unit": -1, "joints": {}})", "m.json"); })
                .find("\"metres_per_unit\" must be a positive number"), std::string::npos);
  nlohmann::json joints;
  for (const char* n : vmp::smpl_joint_names()) joints[n] = "x";
  joints["tail"] = "y";
  EXPECT_NE(error_of([&] { vmp::parse_rig_map(nlohmann::json{{"joints", joints}}.dump(), "m.json"); })
                .find("\"tail\" is not one of SMPL's 24 joint names"), std::string::npos);
  EXPECT_NE(error_of([] { vmp::load_rig_map("/nonexistent/map.json"); }).find("cannot open the rig map"), std::string::npos);
}

// The skeleton an .amc is read with: named after the subject (CMU: 01.asf for 01_02.amc) or the
// actor (HDM05: HDM_bd.asf for HDM_bd_kick_001_120.amc, beside other actors' skeletons).
TEST(AsfAmc, SkeletonBesideTheMotionIsFoundByItsName) {
  const fs::path d = fs::path(testing::TempDir()) / "asf_beside";
  fs::remove_all(d);
  fs::create_directories(d);
  for (const char* f : {"01.asf", "HDM_bd.asf", "HDM_bk.asf", "HDM_bd_kick_001_120.amc", "01_02.amc", "lone_07.amc"})
    std::ofstream(d / f) << "\n";
  EXPECT_EQ(vmp::asf_beside((d / "HDM_bd_kick_001_120.amc").string()), (d / "HDM_bd.asf").string());
  EXPECT_EQ(vmp::asf_beside((d / "01_02.amc").string()), (d / "01.asf").string());
  // No skeleton by name and several beside it: a clear error that says how to give one.
  EXPECT_NE(error_of([&] { vmp::asf_beside((d / "lone_07.amc").string()); }).find("there are several beside it"),
            std::string::npos);
}

// Every motion file of ../shared/data converts (BVH, and AMC with its ASF; at its own rate, every
// frame), and the total is said.
TEST(SharedDataBvh, EveryClipConverts) {
  const std::string root = vmp_test::shared_data("README.md");
  if (root.empty()) VMP_SKIP("shared-data", "../shared/data is not beside the checkout");
  const auto start = std::chrono::steady_clock::now();
  std::map<std::string, std::pair<size_t, double>> per_folder;  // clips, minutes
  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(fs::path(root).parent_path()))
    if (e.path().extension() == ".bvh" || e.path().extension() == ".amc") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  for (const std::string& f : files) {
    vmp::MotionClip m;
    try {
      m = vmp::load_motion(f, body());
    } catch (const engine::Error& e) {
      ADD_FAILURE() << e.what();
      continue;
    }
    const std::string folder = fs::relative(fs::path(f).parent_path(), fs::path(root).parent_path()).string();
    per_folder[folder].first += 1;
    per_folder[folder].second += m.frames / m.fps / 60;
  }
  size_t clips = 0;
  double minutes = 0;
  for (const auto& [folder, n] : per_folder) {
    std::printf("  %-20s %4zu clips %6.1f min\n", folder.c_str(), n.first, n.second);
    clips += n.first, minutes += n.second;
  }
  std::printf("converted %zu clips (BVH, and AMC with the ASF beside it), %.1f minutes, in %.0f s\n", clips, minutes,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  EXPECT_EQ(clips, files.size());
  EXPECT_GT(minutes, 48.0) << "../shared/data's README says about 51 minutes";
}


// Acclaim's conventions on a skeleton small enough to work out by hand: a bone's dofs turn about the
// axes of its own frame C (here turned 90 degrees about z, so its x is the world's y), the dofs of a
// bone compose as fixed axes in x, y, z order (R = Rz Ry Rx), and a bone starts at its parent's end.
TEST(AsfAmc, ConventionsByHand) {
  const std::string asf = R"(:version 1.10
:units
  length 0.0254
  angle deg
:root
   order TX TY TZ RX RY RZ
   axis XYZ
   position 0 0 0
   orientation 0 0 0
:bonedata
  begin
     name a
     direction 1 0 0
     length 2
     axis 0 0 90 XYZ
     dof rx
  end
  begin
     name b
     direction 1 0 0
     length 1
     axis 0 0 0 XYZ
     dof rx rz
  end
:hierarchy
  begin
    root a
    a b
  end
)";
  const std::string amc = ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 0\na 90\nb 90 90\n";
  std::istringstream sa(asf), sm(amc);
  const vmp::AsfSkeleton sk = vmp::parse_asf(sa, "hand.asf");
  EXPECT_NEAR(sk.metres_per_unit(), 1.0, 1e-12) << "length 0.0254: a unit is an inch / 0.0254, a metre";
  const vmp::BvhMotion m = vmp::bvh_from_asf_amc(sk, vmp::parse_amc(sm, sk, "hand.amc"), 30);
  const auto p = m.world_positions(0);
  // a (rx 90 about its frame's x, the world's y) turns its bone (1, 0, 0) to (0, 0, -1): b starts at 2 (0, 0, -1).
  const int b = m.find("b");
  EXPECT_LT(glm::distance(p[b], Vec(0, 0, -2)), 1e-9) << p[b].x << " " << p[b].y << " " << p[b].z;
  // b: Rz(90) Rx(90) on top of a's turn M_a: (1, 0, 0) -> Rx -> (1, 0, 0) -> Rz -> (0, 1, 0) -> M_a -> (-1, 0, 0)... worked
  // out as M_a = Rz(90) Rx(90) Rz(-90), so its end is b's start plus M_a (0, 1, 0).
  const int end = [&] { for (size_t j = 0; j < m.joints.size(); ++j) if (m.joints[j].name == "b_end") return int(j); return -1; }();
  ASSERT_GE(end, 0);
  const glm::dmat3 Rz90 = vmp::geo::rows({0, -1, 0}, {1, 0, 0}, {0, 0, 1}), Rx90 = vmp::geo::rows({1, 0, 0}, {0, 0, -1}, {0, 1, 0});
  const Vec want = p[b] + Rz90 * Rx90 * glm::transpose(Rz90) * Vec(0, 1, 0);
  EXPECT_LT(glm::distance(p[end], want), 1e-9) << p[end].x << " " << p[end].y << " " << p[end].z;
}

}  // namespace

namespace {

// CMU take 02_01 in CMU's own ASF/AMC and in the MotionBuilder-friendly BVH: the same capture. That
// conversion's skeleton has other bone lengths (and no thorax), so positions differ, but Acclaim's
// forward kinematics (vmp/motion/asf_motion.h) must point the limb bones where the BVH's point, up to
// the conversion's own rest directions.
TEST(AsfAmc, ForwardKinematicsPointsTheBonesAsTheMotionBuilderBvh) {
  const std::string asf = vmp_test::shared_data("cmu-asf-amc/02/02.asf"), amc = vmp_test::shared_data("cmu-asf-amc/02/02_01.amc"),
                    mb = vmp_test::shared_data("cmu-mb/02_01.bvh");
  if (asf.empty() || amc.empty() || mb.empty()) VMP_SKIP("shared-data", "../shared/data's CMU 02_01 is not beside the checkout");
  const vmp::AsfSkeleton sk = vmp::load_asf(asf);
  const vmp::BvhMotion a = vmp::bvh_from_asf_amc(sk, vmp::load_amc(amc, sk), 120), b = vmp::load_bvh(mb);
  ASSERT_EQ(a.frames.size(), b.frames.size());
  const vmp::RigMap& ra = vmp::known_rig("cmu-asf-amc");
  const vmp::RigMap& rb = vmp::recognise_rig(b, mb);
  // Femurs, tibias, feet, upper and lower arms, and the lower and upper back.
  const int bones[][2] = {{1, 4}, {2, 5}, {4, 7}, {5, 8}, {7, 10}, {8, 11}, {16, 18}, {17, 19}, {18, 20}, {19, 21}, {3, 6}, {6, 9}};
  double worst = 0;
  int worst_bone = 0;
  std::vector<double> per_bone(24, 0);
  for (size_t t = 0; t < a.frames.size(); ++t) {
    const auto pa = vmp::rig_positions_as_smpl(a, ra, t), pb = vmp::rig_positions_as_smpl(b, rb, t);
    for (const auto& bone : bones) {
      const double d = angle_deg(pa[bone[1]] - pa[bone[0]], pb[bone[1]] - pb[bone[0]]);
      per_bone[bone[1]] = std::max(per_bone[bone[1]], d);
      if (d > worst) worst = d, worst_bone = bone[1];
    }
  }
  std::vector<double> mean(24, 0);
  for (size_t t = 0; t < a.frames.size(); ++t) {
    const auto pa = vmp::rig_positions_as_smpl(a, ra, t), pb = vmp::rig_positions_as_smpl(b, rb, t);
    for (const auto& bone : bones) mean[bone[1]] += angle_deg(pa[bone[1]] - pa[bone[0]], pb[bone[1]] - pb[bone[0]]) / a.frames.size();
  }
  for (const auto& bone : bones) {
    std::printf("  bone to %-15s %5.2f degrees on average, at most %5.2f\n", vmp::smpl_joint_names()[bone[1]], mean[bone[1]], per_bone[bone[1]]);
    // Nearly constant offsets: the conversion's rest skeleton points its bones a few degrees away from
    // the ASF's (its feet, with another axis frame, 10 to 16 degrees); a wrong convention here is tens
    // of degrees and changes from frame to frame (ConventionsByHand pins the conventions down exactly).
    const bool foot = bone[1] == 10 || bone[1] == 11;
    EXPECT_LT(mean[bone[1]], foot ? 20.0 : 6.0) << vmp::smpl_joint_names()[bone[1]];
    EXPECT_LT(per_bone[bone[1]] - mean[bone[1]], foot ? 8.0 : 3.0) << vmp::smpl_joint_names()[bone[1]];
  }
  std::printf("ASF/AMC 02_01 vs the MotionBuilder BVH: limb bones within %.2f degrees over %zu frames\n", worst, a.frames.size());
  EXPECT_LT(worst, 25.0) << "degrees, at the bone to " << vmp::smpl_joint_names()[worst_bone];
}


// The same take's ASF/AMC and MotionBuilder BVH retargeted: the chest (spine3) and the collars turn
// alike. CMU's ASF starts both clavicles at the top of the thorax, on the midline, where they fix no
// turn about the spine: a chest aimed at them spun by 137 degrees on average, and the collars turned
// it back (the ASF takes' local rotations then look like no other rig's to the prior).
TEST(AsfAmc, TheChestTurnsAsInTheSameTakesBvh) {
  const std::string asf = vmp_test::shared_data("cmu-asf-amc/02/02.asf"), amc = vmp_test::shared_data("cmu-asf-amc/02/02_01.amc"),
                    mb = vmp_test::shared_data("cmu-mb/02_01.bvh");
  if (asf.empty() || amc.empty() || mb.empty()) VMP_SKIP("shared-data", "../shared/data's CMU 02_01 is not beside the checkout");
  const vmp::MotionClip a = vmp::motion_from_asf_amc(asf, amc, body()), b = vmp::motion_from_bvh(vmp::load_bvh(mb), body(), mb);
  ASSERT_EQ(a.frames, b.frames);
  auto mean_turn = [](const vmp::MotionClip& m, int j) {
    double s = 0;
    for (uint32_t t = 0; t < m.frames; ++t) s += glm::length(vmp::geo::vec3(&m.poses[size_t(t) * 72 + 3 * j])) * 180 / M_PI;
    return s / m.frames;
  };
  for (int j : {9, 13, 14}) {
    const double ta = mean_turn(a, j), tb = mean_turn(b, j);
    std::printf("  %-12s turns %5.1f degrees on average from the ASF/AMC, %5.1f from the BVH\n", vmp::smpl_joint_names()[j], ta, tb);
    EXPECT_LT(ta, 30.0) << vmp::smpl_joint_names()[j];
    EXPECT_LT(std::fabs(ta - tb), 15.0) << vmp::smpl_joint_names()[j];
  }
}


}  // namespace
