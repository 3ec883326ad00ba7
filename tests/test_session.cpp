// SPDX-License-Identifier: MIT
// The embedding API (vmp/vmp.h): results on the tiny random-init model, and each documented error
// kind for the caller's mistakes (bad model path, wrong input shapes, a device that does not exist).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "tests/kernel_check.h"
#include "vmp/model/model.h"
#include "vmp/model/model_folder.h"
#include "vmp/capture/video_frames.h"
#include "vmp/vmp.h"

namespace {

const std::string kWalk = std::string(VMP_SOURCE_DIR) + "/vmp/data/walk_131_01.npz";

template <class F>
vmp::Error::Kind kind_of(F&& f, std::string* message = nullptr) {
  try {
    f();
  } catch (const vmp::Error& e) {
    if (message) *message = e.what();
    return e.kind();
  }
  ADD_FAILURE() << "no vmp::Error was thrown";
  return vmp::Error::Kind::internal;
}

vmp::SessionOptions tiny() {
  vmp::SessionOptions o;
  o.config = "tiny";
  return o;
}

vmp::Session& session() {
  static vmp::Session s(tiny());
  return s;
}

// A Session owns its device, so DeviceTest's check does not see it: the same check on the shared
// Session (and on any a test makes), with VMP_VALIDATE=sync as ctest sets it. A validation message
// fails the test that caused it.
class SessionTest : public ::testing::Test {
 protected:
  void SetUp() override { at_start_ = session().validation_messages(); }
  void TearDown() override { vmp_test::expect_no_validation_messages(session(), at_start_); }

 private:
  uint64_t at_start_ = 0;
};

TEST_F(SessionTest, VersionAndDevices) {
  EXPECT_STREQ(vmp::version(), VMP_VERSION_STRING);
  const auto devices = vmp::list_devices();
  ASSERT_FALSE(devices.empty());
  EXPECT_FALSE(devices[0].name.empty());
  EXPECT_FALSE(session().trained());
  EXPECT_NE(session().weights().find("not trained"), std::string::npos);
  EXPECT_EQ(session().latent_size(), 32u);
  // ctest runs every test with VMP_VALIDATE=sync: the Session's own device must have the layer on, or
  // the fixture's message check would pass vacuously.
  const char* v = std::getenv("VMP_VALIDATE");
  if (v && std::string(v) != "0") {
    EXPECT_TRUE(session().validating());
  }
}

TEST_F(SessionTest, RectifyDecodeSampleAndPose) {
  const vmp::MotionClip walk = vmp::read_motion(kWalk);
  ASSERT_EQ(walk.frames, 75u);
  const vmp::MotionClip clean = session().rectify(walk);
  EXPECT_EQ(clean.frames, 75u);
  EXPECT_EQ(clean.fps, 25);
  const std::vector<float> z = session().encode(walk);
  EXPECT_EQ(z.size(), 32u);
  const vmp::MotionClip d = session().decode(z, 9);
  EXPECT_EQ(d.frames, 9u);
  const auto s = session().sample(2, 5, 3);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_NE(s[0].poses, s[1].poses);
  std::vector<float> joints, verts;
  session().pose(walk, joints, verts);
  EXPECT_EQ(joints.size(), 75u * 72);
  EXPECT_EQ(verts.size(), 75u * 6890 * 3);
  // The pelvis follows the file's translation.
  EXPECT_NEAR(joints[72 * 74] - joints[0], walk.trans[3 * 74] - walk.trans[0], 1e-4);
}

TEST_F(SessionTest, CaptureOnFramesInMemoryMatchesTheModelFolderRoute) {
  std::vector<vmp::Image> frames(6);
  vmp::CaptureSettings settings;
  for (int t = 0; t < 6; ++t) {
    frames[t].width = 96, frames[t].height = 64;
    frames[t].bgr.assign(96 * 64 * 3, uint8_t(30 * t));
    settings.boxes.push_back(t == 2 ? std::nullopt : std::optional<vmp::PersonBox>(vmp::PersonBox{20, 5, 30, 50}));
  }
  const vmp::CaptureResult c = session().capture(frames, 30, settings);
  EXPECT_EQ(c.motion.frames, 6u);
  EXPECT_EQ(c.motion.fps, 30);
  EXPECT_EQ(c.joints.size(), 6u * 72);
  EXPECT_EQ(c.joints_2d.size(), 6u * 48);
  EXPECT_EQ(c.person_found, (std::vector<bool>{true, true, false, true, true, true}));
  EXPECT_FLOAT_EQ(c.boxes[2].x, 20);
  // The same weights from a folder give the same capture.
  const std::string dir = testing::TempDir() + "/vmp_session_model";
  vmp::write_random_model(dir, "tiny");
  vmp::SessionOptions o;
  o.model = dir;
  vmp::Session from_folder(o);
  EXPECT_TRUE(from_folder.trained());
  const vmp::CaptureResult f = from_folder.capture(frames, 30, settings);
  for (size_t i = 0; i < c.motion.poses.size(); ++i) ASSERT_NEAR(f.motion.poses[i], c.motion.poses[i], 1e-5) << i;
  vmp_test::expect_no_validation_messages(from_folder);
  std::filesystem::remove_all(dir);
}

// The shipped landmark capture model through the embedding API: live capture of the first frames of the
// bundled real clip gives the same motion as capture() of them (fewer frames than one window: exactly),
// and frames are refused as documented.
TEST(SessionLive, LiveCaptureOfAShortClipIsCapture) {
  ASSERT_FALSE(vmp::shipped_capture_folder().empty()) << "vmp/data/capture is missing";
  vmp::SessionOptions o;
  o.model = vmp::shipped_capture_folder();
  vmp::Session s(o);
  vmp::FrameSource src(std::string(VMP_SOURCE_DIR) + "/vmp/data/video/pose_squats.mp4");
  std::vector<vmp::Image> frames;
  for (cv::Mat m; frames.size() < 6 && src.read(m);)
    frames.push_back({m.cols, m.rows, std::vector<uint8_t>(m.data, m.data + m.total() * 3)});
  const vmp::CaptureResult batch = s.capture(frames, src.fps());
  std::unique_ptr<vmp::LiveCapture> live = s.live();
  for (size_t i = 0; i < frames.size(); ++i) EXPECT_TRUE(live->push(frames[i], double(i) / src.fps()).empty());
  const std::vector<vmp::LiveFrame> early = live->provisional();
  ASSERT_EQ(early.size(), frames.size()) << "none final yet: every frame, provisional";
  EXPECT_TRUE(early.back().provisional);
  EXPECT_TRUE(live->push(frames[2], 0.1).empty()) << "a timestamp going back is skipped";
  EXPECT_EQ(live->skipped(), 1u);
  vmp::Image wrong = frames[0];
  wrong.bgr.pop_back();
  EXPECT_EQ(kind_of([&] { live->push(wrong, 99.0); }), vmp::Error::Kind::invalid_argument);
  const std::vector<vmp::LiveFrame> got = live->finish();
  ASSERT_EQ(got.size(), frames.size());
  for (size_t t = 0; t < got.size(); ++t) {
    EXPECT_FALSE(got[t].provisional);
    for (int k = 0; k < 72; ++k) EXPECT_NEAR(got[t].joints[k], batch.joints[t * 72 + k], 1e-5) << t;
    for (int k = 0; k < 72; ++k) EXPECT_NEAR(got[t].poses[k], batch.motion.poses[t * 72 + k], 1e-4) << t;
  }
  EXPECT_GT(live->first_latency_s(), live->latency_s());
  EXPECT_EQ(kind_of([&] { live->push(frames[0], 100.0); }), vmp::Error::Kind::invalid_argument);
  vmp_test::expect_no_validation_messages(s);
  EXPECT_EQ(kind_of([] { session().live(); }), vmp::Error::Kind::invalid_argument) << "the tiny model has no lifter";
}

TEST_F(SessionTest, ErrorsHaveTheirDocumentedKinds) {
  using K = vmp::Error::Kind;
  std::string msg;
  vmp::SessionOptions bad = tiny();
  bad.model = "/nonexistent/model";
  EXPECT_EQ(kind_of([&] { vmp::Session s(bad); }, &msg), K::file);
  EXPECT_NE(msg.find("/nonexistent/model"), std::string::npos) << msg;
  vmp::SessionOptions far = tiny();
  far.device = "17";
  EXPECT_EQ(kind_of([&] { vmp::Session s(far); }, &msg), K::device);
  EXPECT_NE(msg.find("17"), std::string::npos) << msg;
  vmp::SessionOptions cfg = tiny();
  cfg.config = "huge";
  EXPECT_EQ(kind_of([&] { vmp::Session s(cfg); }), K::invalid_argument);
  vmp::SessionOptions body = tiny();
  body.body = "/nonexistent/smpl.npz";
  EXPECT_EQ(kind_of([&] { vmp::Session s(body); }), K::file);

  EXPECT_EQ(kind_of([] { session().decode(std::vector<float>(3), 16); }), K::invalid_argument);
  EXPECT_EQ(kind_of([] { session().decode(std::vector<float>(32), 0); }), K::invalid_argument);
  vmp::MotionClip broken;
  broken.frames = 4, broken.fps = 25;
  broken.poses.resize(4 * 72);  // no trans
  EXPECT_EQ(kind_of([&] { session().rectify(broken); }), K::invalid_argument);
  EXPECT_EQ(kind_of([] { session().rectify(vmp::MotionClip{}); }), K::invalid_argument);
  std::vector<vmp::Image> frames(2);
  frames[0].width = frames[1].width = 8, frames[0].height = frames[1].height = 8;
  frames[0].bgr.resize(8 * 8 * 3);
  frames[1].bgr.resize(10);  // the wrong byte count
  EXPECT_EQ(kind_of([&] { session().capture(frames, 25); }, &msg), K::invalid_argument);
  EXPECT_NE(msg.find("frame 1"), std::string::npos) << msg;
  EXPECT_EQ(kind_of([] { session().capture({}, 25); }), K::invalid_argument);
  EXPECT_EQ(kind_of([] { session().capture_file("/nonexistent.mp4"); }), K::file);
  EXPECT_EQ(kind_of([] { vmp::read_motion("/nonexistent.npz"); }), K::file);
  EXPECT_EQ(kind_of([] { vmp::write_motion("out.txt", vmp::read_motion(kWalk)); }), K::invalid_argument);
}

}  // namespace
