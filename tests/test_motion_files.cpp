// SPDX-License-Identifier: MIT
// The tools' file and sequence plumbing, on the CPU: .npz strings, AMASS motions (read, written,
// resampled, to and from the model's features), the SMPL BVH writer, windows and their blend, person
// boxes (files, gaps, smoothing, crops) and atomic output.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <random>

#include "engine/error.h"
#include "vmp/body/synthetic_body.h"
#include "vmp/capture/person_track.h"
#include "vmp/io/atomic_file.h"
#include "vmp/io/bvh.h"
#include "vmp/io/npz.h"
#include "vmp/math/rotations.h"
#include "vmp/motion/clip_windows.h"
#include "vmp/motion/clips.h"
#include "vmp/motion/smpl_bvh.h"

namespace {

std::string tmp(const std::string& name) { return testing::TempDir() + "/vmp_motion_files_" + name; }

const vmp::BodyModel& body() {
  static const vmp::BodyModel b = vmp::make_synthetic_body().model;
  return b;
}

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const engine::Error& e) {
    return e.what();
  }
  return "";
}

vmp::MotionClip random_motion(uint32_t frames, double fps, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  vmp::MotionClip m;
  m.frames = frames, m.fps = fps;
  m.poses.resize(size_t(frames) * 72);
  m.trans.resize(size_t(frames) * 3);
  m.betas.resize(10);
  for (float& x : m.poses) x = 1.2f * u(rng);
  for (float& x : m.trans) x = 2 * u(rng);
  for (float& x : m.betas) x = u(rng);
  return m;
}

// Rotation matrices of two axis-angle vectors agree (axis-angle itself is not unique near pi).
void expect_same_rotation(const float* a, const float* b, double tol, const std::string& what) {
  float Ra[9], Rb[9];
  vmp::rot::axis_angle_to_matrix(a, Ra);
  vmp::rot::axis_angle_to_matrix(b, Rb);
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(Ra[k], Rb[k], tol) << what;
}

TEST(Npz, StringsRoundTripAndNumpyStringsRead) {
  const std::string path = tmp("strings.npz");
  vmp::write_npz(path, {{"gender", vmp::NpzArray::string("female")}, {"x", {{2}, {1.5, -2}}}});
  const vmp::NpzFile f(path);
  ASSERT_EQ(f.get("gender").text.size(), 1u);
  EXPECT_EQ(f.get("gender").text[0], "female");
  EXPECT_EQ(f.floats("x"), (std::vector<float>{1.5f, -2.f}));
  // A numpy '|S' byte string, as older AMASS files hold gender.
  std::string header = "{'descr': '|S4', 'fortran_order': False, 'shape': (), }";
  while ((10 + header.size() + 1) % 64) header += ' ';
  header += '\n';
  std::string npy = std::string("\x93NUMPY\x01\x00", 8) + char(header.size()) + char(0) + header + std::string("male", 4);
  const vmp::NpyArray a = vmp::parse_npy(reinterpret_cast<const uint8_t*>(npy.data()), npy.size(), "test");
  ASSERT_EQ(a.text.size(), 1u);
  EXPECT_EQ(a.text[0], "male");
  EXPECT_NE(error_of([&] { vmp::write_npz(path, {{"bad", {{3}, {1, 2}}}}); }).find("has 2 values for a shape of 3"), std::string::npos);
  std::remove(path.c_str());
}

TEST(MotionFile, AmassRoundTripKeepsEverything) {
  const vmp::MotionClip m = random_motion(13, 30, 1);
  const std::string path = tmp("amass.npz");
  vmp::save_motion_npz(path, m);
  const vmp::NpzFile f(path);
  EXPECT_EQ(f.get("poses").shape, (std::vector<uint64_t>{13, 72}));
  EXPECT_EQ(f.get("trans").shape, (std::vector<uint64_t>{13, 3}));
  EXPECT_EQ(f.get("betas").shape, (std::vector<uint64_t>{10}));
  EXPECT_EQ(f.get("mocap_framerate").values, (std::vector<double>{30}));
  EXPECT_EQ(f.get("gender").text, (std::vector<std::string>{"neutral"}));
  const vmp::MotionClip r = vmp::load_motion(path, body());
  EXPECT_EQ(r.frames, 13u);
  EXPECT_EQ(r.fps, 30);
  EXPECT_EQ(r.poses, m.poses);
  EXPECT_EQ(r.trans, m.trans);
  EXPECT_EQ(r.betas, m.betas);
  std::remove(path.c_str());
}

TEST(MotionFile, SmplHPosesKeepTheBodyJoints) {
  const std::string path = tmp("smplh.npz");
  std::vector<double> poses(5 * 156);
  for (size_t i = 0; i < poses.size(); ++i) poses[i] = 0.001 * double(i % 156);
  vmp::write_npz(path, {{"poses", {{5, 156}, poses}}, {"trans", {{5, 3}, std::vector<double>(15, 0.5)}},
                        {"betas", {{16}, std::vector<double>(16, 0.25)}}, {"mocap_framerate", {{}, {120}}}});
  const vmp::MotionClip m = vmp::load_motion(path, body());
  EXPECT_EQ(m.frames, 5u);
  EXPECT_EQ(m.fps, 120);
  EXPECT_FLOAT_EQ(m.poses[72 + 65], float(0.001 * 65));  // frame 1, last body joint
  EXPECT_EQ(m.poses[72 + 66], 0.f);                      // SMPL's hand joints at rest
  EXPECT_EQ(m.betas, std::vector<float>(10, 0.25f));
  std::remove(path.c_str());
}

TEST(MotionFile, BadFilesAreClearErrors) {
  EXPECT_NE(error_of([] { vmp::load_motion(tmp("absent.npz"), body()); }).find("cannot open"), std::string::npos);
  EXPECT_NE(error_of([] { vmp::load_motion("motion.txt", body()); }).find("not a motion file vmp reads"), std::string::npos);
  const std::string path = tmp("bad.npz");
  vmp::write_npz(path, {{"poses", {{4, 70}, std::vector<double>(280, 0)}}});
  EXPECT_NE(error_of([&] { vmp::load_motion(path, body()); }).find("'poses' must be [frames, 72]"), std::string::npos);
  vmp::write_npz(path, {{"poses", {{0, 72}, {}}}});
  EXPECT_NE(error_of([&] { vmp::load_motion(path, body()); }).find("no frames"), std::string::npos);
  std::vector<double> nan(72, 0);
  nan[7] = std::nan("");
  vmp::write_npz(path, {{"poses", {{1, 72}, nan}}});
  EXPECT_NE(error_of([&] { vmp::load_motion(path, body()); }).find("'poses': value 7 is not finite"), std::string::npos);
  vmp::write_npz(path, {{"poses", {{2, 72}, std::vector<double>(144, 0)}}, {"trans", {{3, 3}, std::vector<double>(9, 0)}}});
  EXPECT_NE(error_of([&] { vmp::load_motion(path, body()); }).find("'trans' must be [frames, 3]"), std::string::npos);
  std::remove(path.c_str());
}

TEST(MotionFile, FeaturesRoundTripWithRelativeTranslation) {
  const vmp::MotionClip m = random_motion(7, 25, 2);
  const std::vector<float> f = vmp::motion_features(m, 2, 5);
  ASSERT_EQ(f.size(), 5u * 157);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(f[k], 0.f);  // relative to the window's first frame
  EXPECT_FLOAT_EQ(f[157 + 1], m.trans[3 * 3 + 1] - m.trans[3 * 2 + 1]);
  const vmp::MotionClip back = vmp::motion_from_features(f, 5, 25);
  for (uint32_t t = 0; t < 5; ++t)
    for (int j = 0; j < 24; ++j)
      expect_same_rotation(&back.poses[t * 72 + 3 * j], &m.poses[(t + 2) * 72 + 3 * j], 1e-5, "frame " + std::to_string(t));
  for (int k = 0; k < 10; ++k) EXPECT_NEAR(back.betas[k], m.betas[k], 1e-6);
}

TEST(MotionFile, CanonicalHeadingTurnsTheClipToFacePlusZAndBack) {
  vmp::MotionClip m = random_motion(3, 25, 6);
  const float yaw = 1.1f;
  for (uint32_t t = 0; t < 3; ++t) m.poses[t * 72] = 0, m.poses[t * 72 + 1] = yaw, m.poses[t * 72 + 2] = 0;  // root: a pure turn
  std::vector<float> f = vmp::motion_features(m, 0, 3);
  EXPECT_NEAR(vmp::canonical_heading(f), yaw, 1e-5);
  const std::vector<float> original = f;
  vmp::turn_features(f, 3, -yaw);
  EXPECT_NEAR(vmp::canonical_heading(f), 0.0, 1e-5);
  // The translation turned with it: its length and height are kept.
  EXPECT_NEAR(std::hypot(f[157], f[159]), std::hypot(original[157], original[159]), 1e-5);
  EXPECT_NEAR(f[158], original[158], 1e-6);
  vmp::turn_features(f, 3, yaw);
  for (size_t i = 0; i < f.size(); ++i) EXPECT_NEAR(f[i], original[i], 1e-5) << i;
}

TEST(MotionFile, ResampleKeepsDurationAndHitsSharedInstants) {
  vmp::MotionClip m = random_motion(121, 120, 3);  // exactly one second
  for (uint32_t t = 0; t < m.frames; ++t) m.trans[3 * t] = float(t) / 120.f;  // x moves 1 m/s
  const vmp::MotionClip r = vmp::resample(m, 25);
  EXPECT_EQ(r.frames, 26u);
  EXPECT_EQ(r.fps, 25);
  // 0.2 s is frame 24 at 120 fps and frame 5 at 25 fps.
  for (int j = 0; j < 24; ++j) expect_same_rotation(&r.poses[5 * 72 + 3 * j], &m.poses[24 * 72 + 3 * j], 1e-5, "joint " + std::to_string(j));
  for (uint32_t t = 0; t < r.frames; ++t) EXPECT_NEAR(r.trans[3 * t], t / 25.0, 1e-5);
  const vmp::MotionClip longer = vmp::resample(m, 25, 30);  // past the end: the last frame repeats
  EXPECT_EQ(longer.frames, 30u);
  EXPECT_NEAR(longer.trans[3 * 29], 1.0, 1e-5);
  const vmp::MotionClip same = vmp::resample(m, 120);
  EXPECT_EQ(same.poses, m.poses);
}

TEST(SmplBvh, EulerAnglesRebuildTheMatrix) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-3.f, 3.f);
  for (int i = 0; i < 200; ++i) {
    float aa[3] = {u(rng), u(rng), u(rng)}, R[9];
    if (i == 0) aa[0] = 0, aa[1] = float(M_PI / 2), aa[2] = 0;  // gimbal lock
    vmp::rot::axis_angle_to_matrix(aa, R);
    const auto e = vmp::matrix_to_euler_zyx(R);
    const double z = e[0] * M_PI / 180, y = e[1] * M_PI / 180, x = e[2] * M_PI / 180;
    const double cz = std::cos(z), sz = std::sin(z), cy = std::cos(y), sy = std::sin(y), cx = std::cos(x), sx = std::sin(x);
    const double want[9] = {cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx, sz * cy, sz * sy * sx + cz * cx,
                            sz * sy * cx - cz * sx, -sy, cy * sx, cy * cx};
    for (int k = 0; k < 9; ++k) EXPECT_NEAR(R[k], want[k], 2e-5) << "case " << i << " element " << k;
  }
}

TEST(SmplBvh, ReadsBackAsTheSmplSkeleton) {
  const vmp::MotionClip m = random_motion(4, 30, 5);
  const std::vector<float> J = vmp::rest_joints_of(body());
  const std::string path = tmp("smpl.bvh");
  vmp::write_smpl_bvh(path, m, J, body().arrays.parents);
  const vmp::BvhMotion b = vmp::load_bvh(path);
  EXPECT_EQ(b.frames.size(), 4u);
  EXPECT_NEAR(b.frame_time, 1.0 / 30, 1e-7);
  // Forward kinematics by hand with SMPL's rule, G_j = G_parent [R_j | J_j - J_parent].
  for (size_t t = 0; t < 4; ++t) {
    std::vector<std::array<double, 12>> G(24);
    const auto world = b.world_positions(t);
    for (int j = 0; j < 24; ++j) {
      float R[9];
      vmp::rot::axis_angle_to_matrix(&m.poses[t * 72 + 3 * j], R);
      const int p = body().arrays.parents[j];
      std::array<double, 12> g{};
      for (int r = 0; r < 3; ++r) {
        const double off = p < 0 ? J[r] + m.trans[t * 3 + r] : J[3 * j + r] - J[3 * p + r];
        for (int c = 0; c < 3; ++c) g[4 * r + c] = R[3 * r + c];
        g[4 * r + 3] = off;
      }
      if (p >= 0) {
        std::array<double, 12> h{};
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 4; ++c)
            for (int k = 0; k < 3; ++k) h[4 * r + c] += G[p][4 * r + k] * g[4 * k + c];
          h[4 * r + 3] += G[p][4 * r + 3];
        }
        g = h;
      }
      G[j] = g;
      const int bj = b.find(vmp::smpl_joint_names()[j]);
      ASSERT_GE(bj, 0) << vmp::smpl_joint_names()[j];
      for (int r = 0; r < 3; ++r) EXPECT_NEAR(world[bj][r], g[4 * r + 3], 1e-4) << "frame " << t << " joint " << j;
    }
  }
  std::remove(path.c_str());
}

TEST(Windows, PlanCoversEveryFrameAndEndsOnTheLast) {
  EXPECT_TRUE(vmp::plan_windows(0, 16, 4).empty());
  auto w = vmp::plan_windows(5, 16, 4);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].length, 5u);
  for (uint32_t frames : {1u, 16u, 17u, 28u, 29u, 97u, 1000u}) {
    w = vmp::plan_windows(frames, 16, 4);
    std::vector<int> covered(frames, 0);
    for (const auto& x : w) {
      EXPECT_LE(x.first + x.length, frames);
      EXPECT_EQ(x.length, std::min(16u, frames));
      for (uint32_t t = 0; t < x.length; ++t) ++covered[x.first + t];
    }
    for (uint32_t t = 0; t < frames; ++t) EXPECT_GE(covered[t], 1) << frames << " frames, frame " << t;
    EXPECT_EQ(w.back().first + w.back().length, frames);
  }
  EXPECT_NE(error_of([] { vmp::plan_windows(10, 4, 4); }).find("overlap must be smaller"), std::string::npos);
}

TEST(Windows, BlendAveragesAndAlignsRelativePositions) {
  // Two windows of a line x = t, each given relative to its first frame, plus a value per window.
  vmp::WindowBlender b(12, 4, 0);
  const vmp::Window w0{0, 8}, w1{4, 8};
  std::vector<float> r0(8 * 4), r1(8 * 4);
  for (uint32_t t = 0; t < 8; ++t) {
    r0[4 * t] = float(t), r0[4 * t + 3] = 1;
    r1[4 * t] = float(t) - 100, r1[4 * t + 3] = 3;  // its position is off by -104 + 4: align moves it back
  }
  b.add(w0, r0, 4, true);
  b.add(w1, r1, 4, true);
  const std::vector<float> out = b.result();
  for (uint32_t t = 0; t < 12; ++t) EXPECT_NEAR(out[4 * t], float(t), 1e-5) << t;
  EXPECT_FLOAT_EQ(out[3], 1);       // only the first window
  EXPECT_FLOAT_EQ(out[4 * 11 + 3], 3);  // only the second
  // Across the overlap the weights move from the first window to the second.
  for (uint32_t t = 5; t < 8; ++t) EXPECT_GT(out[4 * t + 3], out[4 * (t - 1) + 3]) << t;
  vmp::WindowBlender gap(3, 1);
  gap.add({0, 1}, {1.f}, 0, false);
  EXPECT_NE(error_of([&] { gap.result(); }).find("frame 1 was in no window"), std::string::npos);
}

TEST(PersonTrack, GapsAreInterpolatedAndSmoothed) {
  std::vector<std::optional<vmp::Box>> raw(7);
  raw[1] = vmp::Box{10, 20, 30, 60};
  raw[5] = vmp::Box{50, 20, 30, 60};
  const vmp::PersonTrack t = vmp::fill_and_smooth(raw, 0, {});
  EXPECT_EQ(t.missing(), 5u);
  EXPECT_FLOAT_EQ(t.boxes[0].x, 10);  // held before the first
  EXPECT_FLOAT_EQ(t.boxes[3].x, 30);  // halfway
  EXPECT_FLOAT_EQ(t.boxes[6].x, 50);  // held after the last
  EXPECT_EQ(vmp::frame_ranges(t.found), "0, 2-4, 6");
  const vmp::PersonTrack s = vmp::fill_and_smooth(raw, 1, {});
  EXPECT_FLOAT_EQ(s.boxes[3].x, 30);
  EXPECT_FLOAT_EQ(s.boxes[0].x, 10);
  const vmp::PersonTrack none = vmp::fill_and_smooth(std::vector<std::optional<vmp::Box>>(3), 2, vmp::Box{1, 2, 3, 4});
  EXPECT_EQ(none.missing(), 3u);
  EXPECT_FLOAT_EQ(none.boxes[2].w, 3);
}

TEST(PersonTrack, BoxFilesAreCheckedEntryByEntry) {
  const std::string path = tmp("boxes.json");
  std::ofstream(path) << "{\"boxes\": [[1, 2, 3, 4], null, [5, 6, 7, 8]]}";
  auto boxes = vmp::load_boxes_json(path, 3);
  ASSERT_EQ(boxes.size(), 3u);
  EXPECT_FALSE(boxes[1].has_value());
  EXPECT_FLOAT_EQ(boxes[2]->h, 8);
  EXPECT_NE(error_of([&] { vmp::load_boxes_json(path, 4); }).find("has 3 entries, the video 4 frames"), std::string::npos);
  std::ofstream(path) << "[[1, 2, 3], null]";
  EXPECT_NE(error_of([&] { vmp::load_boxes_json(path, 2); }).find("entry 0 must be [x, y, w, h] or null"), std::string::npos);
  std::ofstream(path) << "[[1, 2, 0, 4]]";
  EXPECT_NE(error_of([&] { vmp::load_boxes_json(path, 1); }).find("positive, finite width"), std::string::npos);
  std::ofstream(path) << "[[1, 2";
  EXPECT_NE(error_of([&] { vmp::load_boxes_json(path, 1); }).find("not valid JSON"), std::string::npos);
  std::remove(path.c_str());
}

TEST(PersonTrack, CropIsTheContextSquareNormalised) {
  cv::Mat img(40, 60, CV_8UC3, cv::Scalar(0, 0, 0));
  img(cv::Rect(20, 10, 20, 20)).setTo(cv::Scalar(255, 255, 255));  // a white square
  const vmp::CropWindow c = vmp::crop_window({20, 10, 20, 20}, 2.f);  // 40 px around it
  EXPECT_FLOAT_EQ(c.side, 40);
  EXPECT_FLOAT_EQ(c.x0, 10);
  EXPECT_FLOAT_EQ(c.y0, 0);
  std::vector<float> out;
  vmp::append_crop(img, c, 8, out);
  ASSERT_EQ(out.size(), 8u * 8 * 3);
  // The centre is white, a corner black; both normalised with ImageNet's red mean and std.
  EXPECT_NEAR(out[(4 * 8 + 4) * 3], (1 - 0.485) / 0.229, 1e-4);
  EXPECT_NEAR(out[0], (0 - 0.485) / 0.229, 1e-4);
}

TEST(AtomicFile, NothingIsLeftWhenTheWriterFails) {
  const std::string path = tmp("atomic.txt");
  std::remove(path.c_str());
  std::string temp;
  try {
    vmp::PendingFile f(path);
    temp = f.temp();
    EXPECT_NE(temp.find(".partial-"), std::string::npos);
    EXPECT_EQ(temp.substr(temp.size() - 4), ".txt");  // the extension stays: writers sniff it
    std::ofstream(f.temp()) << "half";
    throw std::runtime_error("failed half way");
  } catch (const std::runtime_error&) {
  }
  EXPECT_FALSE(std::ifstream(temp).good());
  EXPECT_FALSE(std::ifstream(path).good());
  vmp::write_file_atomically(path, std::string("whole"));
  std::string s;
  std::ifstream(path) >> s;
  EXPECT_EQ(s, "whole");
  std::remove(path.c_str());
}

}  // namespace
