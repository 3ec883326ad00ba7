// SPDX-License-Identifier: MIT
// The `vmp` command end to end on lavapipe with a random-init tiny model: capture on a rendered video
// writes every output, they parse back and match the library call; rectify keeps frame count and rate;
// sample and interpolate; and bad inputs give clear errors and leave no output behind.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <thread>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "tests/kernel_check.h"
#include "tests/skip.h"
#include "vmp/body/synthetic_body.h"
#include "vmp/capture/batch.h"
#include "vmp/capture/capture_pipeline.h"
#include "vmp/capture/video_frames.h"
#include "vmp/io/bvh.h"
#include "vmp/io/npz.h"
#include "vmp/math/geometry.h"
#include "vmp/math/rotations.h"
#include "vmp/model/model_folder.h"
#include "vmp/model/prior_eval.h"
#include "vmp/model/prior_heldout.h"
#include "vmp/motion/smpl_bvh.h"
#include "vmp/view/view_page.h"

namespace fs = std::filesystem;
namespace geo = vmp::geo;

namespace {

const std::string kWalk = std::string(VMP_SOURCE_DIR) + "/vmp/data/walk_131_01.npz";

struct ToolRun {
  int rc = -1;
  std::string out, err;
};

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

class VmpTool : public vmp_test::DeviceTest {
 protected:
  static std::string dir() { return testing::TempDir() + "/vmp_tool"; }
  static std::string model() { return dir() + "/model"; }
  static std::string video() { return dir() + "/walk.avi"; }
  void expect_rectify_keeps_frames(const std::string& clip, uint32_t expected_frames);

  static ToolRun vmp(const std::string& args) {
    const std::string o = dir() + "/stdout.txt", e = dir() + "/stderr.txt";
    ToolRun r;
    const int status = std::system((std::string(VMP_TOOL) + " " + args + " > " + o + " 2> " + e).c_str());
    r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(o), r.err = slurp(e);
    return r;
  }

  static void SetUpTestSuite() {
    fs::remove_all(dir());
    fs::create_directories(dir());
    vmp::write_random_model(model(), "tiny");
    // 1.2 s of the bundled walk at 25 fps: 30 frames, in 5 windows of the tiny encoder's 8 frames
    // overlapping by a quarter (2): they start at 0, 6, 12, 18 and 24.
    const ToolRun r = vmp("render " + kWalk + " -o " + video() + " --seconds 1.2 --width 320 --height 240 -q");
    ASSERT_EQ(r.rc, 0) << r.err;
  }

  // The command fails with exit status 1 and one "vmp: error: ..." line holding `message`, and leaves
  // `output` unwritten.
  static void expect_clear_error(const std::string& args, const std::string& message, const std::string& output) {
    const ToolRun r = vmp(args);
    EXPECT_EQ(r.rc, 1) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("vmp: error: "), std::string::npos) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(output)) << args;
  }

  // Any output's temporary file (vmp::PendingFile: `<stem>.partial-<pid><ext>`), or only the one
  // of the output whose stem is given.
  static bool has_partial_files(const std::string& folder, const std::string& stem = "") {
    std::error_code ec;
    for (const auto& e : fs::recursive_directory_iterator(folder, ec)) {
      const std::string name = e.path().filename().string();
      if (name.find(".partial-") != std::string::npos && name.rfind(stem, 0) == 0) return true;
    }
    return false;
  }
};

TEST_F(VmpTool, CaptureWritesOutputsThatParseBackAndMatchTheLibrary) {
  const std::string out = dir() + "/capture";
  const ToolRun r = vmp("capture " + video() + " -o " + out + " --model " + model() + " --overlay " + out + "/overlay.mp4 -q");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("captured 30 frames (320x240, 25.00 fps) in 5 windows of 8 frames"), std::string::npos) << r.out;

  const vmp::NpzFile npz(out + "/motion.npz");
  EXPECT_EQ(npz.get("poses").shape, (std::vector<uint64_t>{30, 72}));
  EXPECT_EQ(npz.get("trans").shape, (std::vector<uint64_t>{30, 3}));
  EXPECT_EQ(npz.get("betas").shape, (std::vector<uint64_t>{10}));
  EXPECT_EQ(npz.get("mocap_framerate").values, (std::vector<double>{25}));
  EXPECT_EQ(npz.get("gender").text, (std::vector<std::string>{"neutral"}));

  const nlohmann::json j = nlohmann::json::parse(slurp(out + "/motion.json"));
  EXPECT_EQ(j["format"], "vmp capture 1");
  EXPECT_EQ(j["frames"], 30);
  EXPECT_EQ(j["fps"], 25.0);
  EXPECT_EQ(j["joint_names"].size(), 24u);
  ASSERT_EQ(j["per_frame"].size(), 30u);
  for (const auto& f : j["per_frame"]) {
    ASSERT_EQ(f["joints_3d"].size(), 24u);
    ASSERT_EQ(f["joints_3d"][0].size(), 3u);
    ASSERT_EQ(f["joints_2d"].size(), 24u);
    ASSERT_EQ(f["camera"].size(), 3u);
    ASSERT_EQ(f["box"].size(), 4u);
    ASSERT_TRUE(f["person_detected"].is_boolean());
  }

  // The BVH, re-read by our reader: its forward kinematics gives the JSON's joints.
  const vmp::BvhMotion bvh = vmp::load_bvh(out + "/motion.bvh");
  ASSERT_EQ(bvh.frames.size(), 30u);
  EXPECT_NEAR(bvh.frame_time, 0.04, 1e-7);
  for (size_t t = 0; t < 30; t += 7) {
    const auto world = bvh.world_positions(t);
    for (int k = 0; k < 24; ++k)
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(world[bvh.find(vmp::smpl_joint_names()[k])][c], j["per_frame"][t]["joints_3d"][k][c].get<double>(), 2e-3)
            << "frame " << t << " joint " << k;
  }

  // The overlay is a video of the input's frames.
  vmp::FrameSource overlay(out + "/overlay.mp4");
  EXPECT_EQ(overlay.width(), 320);
  cv::Mat frame;
  size_t frames = 0;
  while (overlay.read(frame)) ++frames;
  EXPECT_EQ(frames, 30u);
  EXPECT_FALSE(has_partial_files(out));

  // The library call gives what the files hold.
  vmp::Model m(dev(), vmp::model_folder(model()));
  const vmp::VideoMotion lib = vmp::capture_video(m, video(), vmp::CaptureOptions{});
  ASSERT_EQ(lib.motion.frames, 30u);
  const std::vector<float> poses = npz.floats("poses"), trans = npz.floats("trans");
  for (size_t i = 0; i < poses.size(); ++i) ASSERT_NEAR(poses[i], lib.motion.poses[i], 1e-5) << i;
  for (size_t i = 0; i < trans.size(); ++i) ASSERT_NEAR(trans[i], lib.motion.trans[i], 1e-6) << i;
  for (size_t t = 0; t < 30; ++t)
    for (int k = 0; k < 24; ++k) {
      EXPECT_NEAR(j["per_frame"][t]["joints_3d"][k][1].get<double>(), lib.joints[t * 72 + 3 * k + 1], 1e-5);
      EXPECT_NEAR(j["per_frame"][t]["joints_2d"][k][0].get<double>(), lib.joints_2d[t * 48 + 2 * k], 1e-3);
    }
  // Frames where the detector missed the person are the ones the JSON marks.
  std::vector<size_t> missing;
  for (size_t t = 0; t < 30; ++t)
    if (!lib.track.found[t]) missing.push_back(t);
  EXPECT_EQ(j["frames_without_person"].get<std::vector<size_t>>(), missing);
}

TEST_F(VmpTool, OneWindowIsExactlyTheModelsCapture) {
  // A clip shorter than the window: capture_video must be Model::capture on the same crops.
  const std::string shorter = dir() + "/short.avi";
  ASSERT_EQ(vmp("render " + kWalk + " -o " + shorter + " --seconds 0.24 --width 320 --height 240 -q").rc, 0);
  vmp::Model m(dev(), vmp::model_folder(model()));
  const vmp::VideoMotion got = vmp::capture_video(m, shorter, vmp::CaptureOptions{});
  ASSERT_EQ(got.motion.frames, 6u);
  ASSERT_EQ(got.windows, 1u);
  vmp::FrameSource src(shorter);
  std::vector<float> images;
  cv::Mat frame;
  for (size_t t = 0; src.read(frame); ++t) vmp::append_crop(frame, got.crops[t], int(m.video_config().image), images);
  const uint32_t W = m.video_config().max_frames;
  images.resize(size_t(W) * m.video_config().image * m.video_config().image * 3, 0.f);
  const vmp::Capture want = m.capture(images, vmp::Clips{1, W, {6}});
  // Model::capture's motion is in the camera frame; capture_video's in the upright world made from
  // the window's clip rotation: its camera_rotation turns one into the other.
  float R[9];
  vmp::rot::rot6d_to_matrix(want.orient.data(), R);
  const geo::Mat camera_from_world = glm::transpose(vmp::upright_world(geo::Vec(R[1], R[4], R[7])));
  float to_camera[9];
  geo::to_rows(camera_from_world, to_camera);
  for (int k = 0; k < 9; ++k) ASSERT_NEAR(got.camera_rotation[k], to_camera[k], 1e-6) << k;
  std::vector<float> seen(got.features);
  vmp::rotate_features(seen.data(), 6, to_camera);
  for (size_t i = 0; i < seen.size(); ++i) ASSERT_NEAR(seen[i], want.motion[i], 2e-5) << i;
  for (size_t i = 0; i < got.cam.size(); ++i) ASSERT_NEAR(got.cam[i], want.cam[i], 1e-6) << i;
  // Posed, the root turns about the rest pelvis: camera joints = M (world joints - pelvis) + pelvis.
  const geo::Vec pelvis = geo::vec3(vmp::rest_joints_of(*m.body(), got.motion.betas).data());
  for (size_t f = 0; f < 6; ++f)
    for (int j = 0; j < 24; ++j) {
      const geo::Vec x = camera_from_world * (geo::vec3(&got.joints[f * 72 + 3 * j]) - pelvis) + pelvis;
      for (int k = 0; k < 3; ++k) ASSERT_NEAR(x[k], want.joints[f * 72 + 3 * j + k], 2e-5) << f << " " << j;
      // The overlay's 2-D joints are the camera-frame joints (less the root translation) projected.
      float X[72], xy[48];
      for (int i = 0; i < 72; ++i) X[i] = want.joints[f * 72 + i] - want.motion[f * 157 + i % 3];
      vmp::project_joints(X, &want.cam[f * 3], got.crops[f], xy);
      for (int k = 0; k < 2; ++k) ASSERT_NEAR(got.joints_2d[f * 48 + 2 * j + k], xy[2 * j + k], 1e-3) << f << " " << j;
    }
}

TEST_F(VmpTool, SilhouetteBoxesFollowTheWholeBody) {
  // The quick start's input (the walk as `vmp render` draws it by default, 640x480) on its plain
  // background, so the body's true box is the bounding box of the pixels that differ from it.
  const std::string clip = dir() + "/walk640.mp4";
  ASSERT_EQ(vmp("render " + kWalk + " -o " + clip + " -q").rc, 0);
  std::vector<cv::Rect> truth;
  {
    vmp::FrameSource src(clip);
    cv::Mat f, diff, sum;
    while (src.read(f)) {
      cv::absdiff(f, cv::Scalar(245, 240, 235), diff);
      cv::transform(diff, sum, cv::Matx13f(1, 1, 1));
      truth.push_back(cv::boundingRect(sum > 40));
    }
  }
  ASSERT_GT(truth.size(), 50u);
  vmp::Model m(dev(), vmp::model_folder(model()));
  auto quality = [&](bool silhouette, size_t& missing) {
    vmp::CaptureOptions o;
    o.silhouette = silhouette;
    const vmp::VideoMotion r = vmp::capture_video(m, clip, o);
    EXPECT_EQ(r.track.boxes.size(), truth.size());
    missing = r.track.missing();
    double iou = 0;
    for (size_t t = 0; t < truth.size(); ++t) {
      const vmp::Box& b = r.track.boxes[t];
      const cv::Rect2f got(b.x, b.y, b.w, b.h), want(truth[t]);
      const float inter = (got & want).area();
      iou += inter / (got.area() + want.area() - inter);
    }
    return iou / truth.size();
  };
  size_t hog_missing = 0, missing = 0;
  const double hog_iou = quality(false, hog_missing), iou = quality(true, missing);
  std::printf("person boxes on the %zu-frame walk: HOG alone %zu frames missed, mean IoU with the true box %.3f; "
              "with the silhouette %zu missed, %.3f\n", truth.size(), hog_missing, hog_iou, missing, iou);
  EXPECT_EQ(missing, 0u);
  EXPECT_GE(iou, 0.75);
  EXPECT_GT(iou, hog_iou + 0.2);
}

TEST_F(VmpTool, CaptureAccuracyAgainstRenderLabels) {
  // The labels `vmp render` writes, and a capture file made from them: exact (after a turn of the
  // world by the capture's camera_rotation) gives zero error; 2-D joints moved by (3, 4) px give 5 px.
  const std::string clip = dir() + "/labelled.avi", labels = dir() + "/labels.json";
  ASSERT_EQ(vmp("render " + kWalk + " -o " + clip + " --seconds 0.4 --width 160 --height 120 --labels " + labels + " -q").rc, 0);
  const nlohmann::json lab = nlohmann::json::parse(slurp(labels));
  ASSERT_EQ(lab["format"], "vmp labels 1");
  ASSERT_EQ(lab["per_frame"].size(), 10u);
  // The 2-D labels are the 3-D ones seen by the video's camera: orthographic, so the pelvis-relative
  // x and y scale alike (pixels per metre) and the 2-D y points down as the camera's y does.
  const auto& f0 = lab["per_frame"][0];
  const double sx = (f0["joints_2d"][15][0].get<double>() - f0["joints_2d"][0][0].get<double>()) /
                    (f0["joints_3d_camera"][15][0].get<double>() - f0["joints_3d_camera"][0][0].get<double>());
  const double sy = (f0["joints_2d"][15][1].get<double>() - f0["joints_2d"][0][1].get<double>()) /
                    (f0["joints_3d_camera"][15][1].get<double>() - f0["joints_3d_camera"][0][1].get<double>());
  EXPECT_GT(sx, 10);
  EXPECT_NEAR(sx, sy, 1e-3 * sx);
  auto capture_file = [&](double dx, double dy) {
    const geo::Mat M = geo::axis_rotation('y', 0.7) * geo::axis_rotation('x', 2.9);  // any world -> camera
    nlohmann::json cap = {{"format", "vmp capture 1"}, {"per_frame", nlohmann::json::array()}};
    cap["camera_rotation"] = nlohmann::json::array();
    for (int r = 0; r < 3; ++r) cap["camera_rotation"].push_back({M[0][r], M[1][r], M[2][r]});
    for (const auto& f : lab["per_frame"]) {
      nlohmann::json j3 = nlohmann::json::array(), j2 = nlohmann::json::array();
      for (int j = 0; j < 24; ++j) {
        const auto& c = f["joints_3d_camera"][j];
        const geo::Vec w = glm::transpose(M) * geo::Vec(c[0].get<double>(), c[1].get<double>(), c[2].get<double>()) + geo::Vec(5, 1, -2);
        j3.push_back({w.x, w.y, w.z});
        j2.push_back({f["joints_2d"][j][0].get<double>() + dx, f["joints_2d"][j][1].get<double>() + dy});
      }
      cap["per_frame"].push_back({{"joints_3d", j3}, {"joints_2d", j2}});
    }
    const std::string path = dir() + "/fake_capture.json";
    std::ofstream(path) << cap.dump();
    return path;
  };
  ToolRun r = vmp("eval --capture " + capture_file(0, 0) + " --labels " + labels);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("MPJPE 0.0 mm (pelvis-aligned), PA-MPJPE 0.0 mm, 2-D 0.0 px"), std::string::npos) << r.out;
  r = vmp("eval --capture " + capture_file(3, 4) + " --labels " + labels);
  EXPECT_NE(r.out.find("2-D 5.0 px"), std::string::npos) << r.out;
  expect_clear_error("eval --capture " + labels + " --labels " + labels, "is not a 'vmp capture 1' file", "");
  expect_clear_error("eval --capture " + capture_file(0, 0), "give both --capture", "");
}

TEST(UprightWorld, IsTheCamerasLevelFrameAboutTheGivenUp) {
  // A level camera: world x right, y up (the camera's -y), z towards the camera.
  const geo::Mat level = vmp::upright_world(geo::Vec(0, -2, 0));
  const geo::Mat want = geo::rows({1, 0, 0}, {0, -1, 0}, {0, 0, -1});
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(level[c][r], want[c][r], 1e-12);
  // Pitched down 30 degrees and rolled 10: a rotation whose y row is the up given, x row level
  // (no vertical part) and as close to the camera's right as that allows.
  const geo::Mat tilt = geo::axis_rotation('z', glm::radians(10.0)) * geo::axis_rotation('x', glm::radians(-30.0));
  const geo::Vec up = tilt * geo::Vec(0, -1, 0);
  const geo::Mat W = vmp::upright_world(up);
  EXPECT_NEAR(glm::determinant(W), 1.0, 1e-12);
  const geo::Mat I = W * glm::transpose(W);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(I[c][r], r == c ? 1.0 : 0.0, 1e-12);
  const geo::Vec y = glm::transpose(W) * geo::Vec(0, 1, 0);  // the world's y axis in camera coordinates
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(y[k], up[k], 1e-12);
  EXPECT_NEAR(glm::dot(glm::transpose(W) * geo::Vec(1, 0, 0), up), 0.0, 1e-12);
  EXPECT_GT((W * geo::Vec(1, 0, 0)).x, 0.9);  // the camera's right stays the world's +x
  // No estimate (a zero up) falls back to the level camera; looking straight down is still a rotation.
  const geo::Mat none = vmp::upright_world(geo::Vec(0.0));
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(none[c][r], want[c][r], 1e-12);
  EXPECT_NEAR(glm::determinant(vmp::upright_world(geo::Vec(1, 0, 0))), 1.0, 1e-12);
}

TEST_F(VmpTool, BoxFileGapsAreReportedAndInterpolated) {
  nlohmann::json boxes = nlohmann::json::array();
  for (int t = 0; t < 30; ++t) boxes.push_back(t == 3 || t == 4 || t == 20 ? nlohmann::json(nullptr) : nlohmann::json{100 + t, 20, 90, 200});
  std::ofstream(dir() + "/boxes.json") << boxes.dump();
  const std::string out = dir() + "/boxed";
  const ToolRun r = vmp("capture " + video() + " -o " + out + " --model " + model() + " --boxes " + dir() + "/boxes.json -q");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("no person detected in 3 of 30 frames (3-4, 20)"), std::string::npos) << r.err;
  const nlohmann::json j = nlohmann::json::parse(slurp(out + "/motion.json"));
  EXPECT_EQ(j["frames_without_person"], (nlohmann::json{3, 4, 20}));
  EXPECT_EQ(j["per_frame"][3]["person_detected"], false);
  // Interpolated between frames 2 and 5, then smoothed over 5 frames: x = 100 + t on a straight line.
  EXPECT_NEAR(j["per_frame"][10]["box"][0].get<double>(), 110, 1e-4);
}

// Rectify keeps a clip's frame count and rate: `clip` is expected to hold `frames` frames.
void VmpTool::expect_rectify_keeps_frames(const std::string& clip, uint32_t expected_frames) {
  const vmp::MotionClip in = vmp::load_motion(clip, vmp::make_synthetic_body().model);
  const uint32_t frames = in.frames;
  const double fps = in.fps;
  EXPECT_EQ(frames, expected_frames);
  const std::string out = dir() + "/rectified.npz";
  const ToolRun r = vmp("rectify " + clip + " -o " + out + " --model " + model() + " -q");
  ASSERT_EQ(r.rc, 0) << r.err;
  const vmp::NpzFile f(out);
  EXPECT_EQ(f.get("poses").shape, (std::vector<uint64_t>{frames, 72}));
  EXPECT_EQ(f.get("trans").shape, (std::vector<uint64_t>{frames, 3}));
  EXPECT_EQ(f.get("mocap_framerate").values[0], fps);
  for (double v : f.get("poses").values) ASSERT_TRUE(std::isfinite(v));
  // Where the prior disagreed with the input, per frame, beside the motion.
  EXPECT_EQ(f.get("prior_residual_deg").shape, (std::vector<uint64_t>{frames}));
  for (double v : f.get("prior_residual_deg").values) ASSERT_TRUE(std::isfinite(v) && v >= 0);
  for (double v : f.get("prior_fallback").values) ASSERT_TRUE(v >= 0 && v <= 1 + 1e-6);
  EXPECT_NE(r.out.find("prior residual"), std::string::npos) << r.out;
}

TEST_F(VmpTool, RectifyKeepsFrameCountAndRate) { expect_rectify_keeps_frames(kWalk, 75); }

TEST_F(VmpTool, RectifyKeepsFrameCountAndRateOfA120FpsClip) {
  const std::string clip = vmp_test::shared_data("cmu/131_02_walk.bvh");
  if (clip.empty()) VMP_SKIP("shared-data", "../shared/data/cmu/131_02_walk.bvh is not beside the checkout");
  expect_rectify_keeps_frames(clip, 1248);
}

TEST_F(VmpTool, ConfigAsksForRandomWeightsOverTheShippedPrior) {
  ASSERT_FALSE(vmp::shipped_prior_folder().empty()) << "vmp/data/prior is missing";
  const ToolRun r = vmp("rectify " + kWalk + " -o " + dir() + "/random.npz --config tiny");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.err.find("using the shipped motion prior"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("random-init 'tiny' weights"), std::string::npos) << r.err;
}

TEST_F(VmpTool, TheShippedPriorSmoothsANoisyWalk) {
  // The bundled clip is CMU 131_01, a high-knee walk held out of the shipped prior's training that the
  // prior reconstructs poorly (alone it takes MPJPE up, 83.7 -> 154 mm); the rectify guard falls back on
  // the denoised input there (40.2 mm), so the default rectify removes the jitter and lowers the error.
  const std::string prior = vmp::shipped_prior_folder();
  ASSERT_FALSE(prior.empty()) << "vmp/data/prior is missing";
  const vmp::BodyModel body = vmp::make_synthetic_body().model;
  const vmp::MotionClip clean = vmp::load_motion(kWalk, body);
  const vmp::MotionClip noisy = vmp::with_noise(clean, {0.1, 0.02, 1});  // the README's noise
  vmp::save_motion_npz(dir() + "/noisy.npz", noisy);
  const ToolRun r = vmp("rectify " + dir() + "/noisy.npz -o " + dir() + "/cleaned.npz");  // the default model
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("using the shipped motion prior"), std::string::npos) << r.err;
  vmp::Model m(dev(), vmp::ModelSources{});
  m.set_body(std::make_shared<vmp::BodyModel>(body));
  const vmp::MotionErrors before = vmp::compare_motions(m, noisy, clean);
  const vmp::MotionErrors after = vmp::compare_motions(m, vmp::load_motion(dir() + "/cleaned.npz", body), clean);
  std::printf("noisy: MPJPE %.1f mm, accel error %.1f mm/frame^2; rectified: %.1f mm, %.1f\n", before.mpjpe,
              before.accel_error, after.mpjpe, after.accel_error);
  EXPECT_LT(after.accel_error, before.accel_error / 5);
  EXPECT_LT(after.mpjpe, before.mpjpe);
  EXPECT_LT(after.accel_pred, 2 * after.accel_gt) << "rectified motion should be about as smooth as the clean one";
  EXPECT_TRUE(std::isfinite(after.mpjpe));
}

TEST_F(VmpTool, SampleIsSeededAndInterpolationEndsOnItsInputs) {
  for (const char* name : {"s1", "s2"})
    ASSERT_EQ(vmp(std::string("sample --n 3 --frames 10 --seed 7 -o ") + dir() + "/" + name + " --model " + model() + " -q").rc, 0);
  const vmp::NpzFile a(dir() + "/s1/sample_002.npz"), b(dir() + "/s2/sample_002.npz"), c(dir() + "/s1/sample_000.npz");
  EXPECT_EQ(a.get("poses").shape, (std::vector<uint64_t>{10, 72}));
  EXPECT_EQ(a.floats("poses"), b.floats("poses"));
  EXPECT_NE(a.floats("poses"), c.floats("poses"));
  // From a clip to itself every step decodes the same latent.
  const ToolRun r = vmp("interpolate " + kWalk + " " + kWalk + " --steps 3 --frames 12 -o " + dir() + "/interp --model " + model() + " -q");
  ASSERT_EQ(r.rc, 0) << r.err;
  const vmp::NpzFile s0(dir() + "/interp/step_000.npz"), s2(dir() + "/interp/step_002.npz");
  EXPECT_EQ(s0.get("poses").shape, (std::vector<uint64_t>{12, 72}));
  const auto p0 = s0.floats("poses"), p2 = s2.floats("poses");
  for (size_t i = 0; i < p0.size(); ++i) ASSERT_NEAR(p0[i], p2[i], 1e-5);
}

TEST_F(VmpTool, InterruptingCaptureLeavesNoPartialFile) {
  const std::string out = dir() + "/interrupted";
  fs::remove_all(out);
  fs::create_directories(out);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {  // the child: a capture whose overlay is written slowly
    setenv("VMP_FAULT_SLOW_WRITES_MS", "200", 1);
    const std::string m = model(), v = video(), o = out, overlay = out + "/overlay.mp4";
    execl(VMP_TOOL, VMP_TOOL, "capture", v.c_str(), "-o", o.c_str(), "--model", m.c_str(), "--overlay", overlay.c_str(),
          "-q", static_cast<char*>(nullptr));
    _exit(127);
  }
  bool partial = false;
  for (int i = 0; i < 600 && !partial; ++i) {  // up to a minute for the model to run
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    // The overlay's own: motion.npz's temporary file comes first, and a signal then would lose it
    // (seen under the sanitizers, where writing it is slow enough for a poll to land on it).
    partial = has_partial_files(out, "overlay.partial-");
  }
  ASSERT_TRUE(partial) << "the overlay's temporary file never appeared";
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 128 + SIGINT) << status;
  EXPECT_FALSE(has_partial_files(out));
  EXPECT_FALSE(fs::exists(out + "/overlay.mp4"));
  EXPECT_TRUE(fs::exists(out + "/motion.npz"));  // finished before the overlay began: complete, and kept
}

// A batch in one process: each video's outputs equal a single capture's, a broken file is reported
// and passed over (exit status 1), the graphs are compiled once for all videos, and a rerun skips
// every complete video; two shards together do the whole manifest.
TEST_F(VmpTool, BatchCaptureMatchesSingleCapturesAndResumes) {
  const std::string d = dir() + "/batch";
  fs::remove_all(d);
  fs::create_directories(d);
  fs::copy_file(video(), d + "/first.avi");
  fs::copy_file(video(), d + "/second.avi");
  std::ofstream(d + "/broken.avi") << "not a video\n";
  std::ofstream(d + "/list.txt") << "first.avi\nbroken.avi\nsecond.avi\n";
  const std::string m = " --model " + model() + " -q";
  const ToolRun single = vmp("capture " + d + "/first.avi -o " + d + "/single" + m);
  ASSERT_EQ(single.rc, 0) << single.err;

  const ToolRun first = vmp("capture --manifest " + d + "/list.txt -o " + d + "/out" + m);
  EXPECT_EQ(first.rc, 1) << "one video failed, so the batch's status is 1\n" << first.err;
  const nlohmann::json s1 = nlohmann::json::parse(slurp(d + "/out/summary-0-of-1.json"));
  EXPECT_EQ(s1["captured"], 2);
  EXPECT_EQ(s1["failed"], 1);
  EXPECT_EQ(s1["graphs_compiled"], 2) << "the same-sized windows of both videos share their graphs";
  ASSERT_EQ(s1["videos"].size(), 3u);
  EXPECT_EQ(s1["videos"][1]["status"], "failed");
  EXPECT_NE(s1["videos"][1]["error"].get<std::string>().find("broken.avi"), std::string::npos);
  const std::string out_first = s1["videos"][0]["output"];
  EXPECT_EQ(fs::path(out_first).filename(), vmp::output_folder_name(d + "/first.avi"));
  EXPECT_EQ(slurp(out_first + "/motion.npz"), slurp(d + "/single/motion.npz"));
  EXPECT_EQ(slurp(out_first + "/motion.bvh"), slurp(d + "/single/motion.bvh"));

  const auto written = fs::last_write_time(out_first + "/motion.npz");
  const ToolRun again = vmp("capture --manifest " + d + "/list.txt -o " + d + "/out" + m);
  EXPECT_EQ(again.rc, 1);
  const nlohmann::json s2 = nlohmann::json::parse(slurp(d + "/out/summary-0-of-1.json"));
  EXPECT_EQ(s2["captured"], 0);
  EXPECT_EQ(s2["skipped_complete"], 2);
  EXPECT_EQ(s2["videos"][0]["status"], "complete");
  EXPECT_EQ(fs::last_write_time(out_first + "/motion.npz"), written);

  for (const char* shard : {"0/2", "1/2"}) {
    const ToolRun r = vmp("capture --manifest " + d + "/list.txt -o " + d + "/sharded --shard " + shard + m);
    EXPECT_EQ(r.rc, std::string(shard) == "1/2" ? 1 : 0) << shard << "\n" << r.err;  // shard 1 has broken.avi
  }
  const nlohmann::json a = nlohmann::json::parse(slurp(d + "/sharded/summary-0-of-2.json"));
  const nlohmann::json b = nlohmann::json::parse(slurp(d + "/sharded/summary-1-of-2.json"));
  EXPECT_EQ(a["captured"].get<int>() + b["captured"].get<int>(), 2);
  EXPECT_EQ(slurp(d + "/sharded/" + vmp::output_folder_name(d + "/second.avi") + "/motion.npz"),
            slurp(d + "/single/motion.npz"));
  EXPECT_FALSE(has_partial_files(d));
}

// --gltf on every command that writes a motion (test_gltf checks the file's contents).
TEST_F(VmpTool, GltfIsWrittenOnRequest) {
  const std::string d = dir() + "/gltf";
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string m = " --model " + model() + " -q";
  const auto is_glb = [](const std::string& path) { return slurp(path).substr(0, 4) == "glTF"; };
  ASSERT_EQ(vmp("convert " + kWalk + " -o " + d + "/walk.npz --gltf " + d + "/walk.glb").rc, 0);
  EXPECT_TRUE(is_glb(d + "/walk.glb"));
  ASSERT_EQ(vmp("rectify " + kWalk + " -o " + d + "/rect.npz --gltf " + d + "/rect.glb" + m).rc, 0);
  EXPECT_TRUE(is_glb(d + "/rect.glb"));
  ASSERT_EQ(vmp("sample --n 2 --frames 8 -o " + d + "/samples --gltf" + m).rc, 0);
  EXPECT_TRUE(is_glb(d + "/samples/sample_001.glb"));
  ASSERT_EQ(vmp("capture " + video() + " -o " + d + "/cap --gltf" + m).rc, 0);
  EXPECT_TRUE(is_glb(d + "/cap/motion.glb"));
  const ToolRun bad = vmp("convert " + kWalk + " -o " + d + "/w2.npz --gltf " + d + "/w2.gltf");
  EXPECT_EQ(bad.rc, 1);
  EXPECT_NE(bad.err.find("must end in .glb"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(d + "/w2.npz"));
}

// The viewer page (its content: test_view_page; in a browser: tests/browser), and its command's errors.
TEST_F(VmpTool, ViewerPagesAreWrittenOnRequest) {
  if (!vmp::view_page_built()) VMP_SKIP("browser", "this build has no viewer page: three.js was not installed (npm)");
  const std::string d = dir() + "/view";
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string m = " --model " + model() + " -q";
  ASSERT_EQ(vmp("capture " + video() + " -o " + d + "/cap --html" + m).rc, 0);
  EXPECT_NE(slurp(d + "/cap/view.html").find("\"name\":\"captured\""), std::string::npos);
  ASSERT_EQ(vmp("rectify " + kWalk + " -o " + d + "/rect.npz" + m).rc, 0);
  const ToolRun view = vmp("view " + d + "/rect.npz " + kWalk + " --reference " + kWalk + " -o " + d + "/view.html");
  ASSERT_EQ(view.rc, 0) << view.err;
  EXPECT_NE(view.out.find("2 motions and the reference, side by side"), std::string::npos) << view.out;
  EXPECT_NE(slurp(d + "/view.html").find("\"name\":\"walk_131_01\""), std::string::npos);
  std::ofstream(d + "/text.mp4") << "this is not a motion\n";
  const struct {
    std::string args, message, output;
  } cases[] = {
      {"view " + kWalk + " -o " + d + "/v.txt", "must end in .html", d + "/v.txt"},
      {"view " + d + "/missing.npz -o " + d + "/v1.html", "missing.npz", d + "/v1.html"},
      {"view " + kWalk + " " + kWalk + " --name one -o " + d + "/v2.html", "give one name per motion", d + "/v2.html"},
      {"view " + kWalk + " --reference " + d + "/text.mp4 -o " + d + "/v3.html", "not a motion file vmp reads", d + "/v3.html"},
  };
  for (const auto& c : cases) expect_clear_error(c.args, c.message, c.output);
  EXPECT_FALSE(has_partial_files(d));
}

TEST_F(VmpTool, HeldOutEvalAndLossPlotWriteTheirReports) {
  const std::string d = dir() + "/heldout";
  fs::create_directories(d + "/root/src");
  fs::copy_file(kWalk, d + "/root/src/walk.npz", fs::copy_options::overwrite_existing);
  ASSERT_EQ(vmp("dataset " + d + "/root -o " + d + "/ds --validation 0.95 -q").rc, 0);
  const ToolRun r = vmp("eval --dataset " + d + "/ds --model " + model() + " --samples 2 --report " + d + "/heldout.md --pictures " +
                        d + "/pics -q");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("reconstruction (clean in)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\nsrc "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\nall "), std::string::npos) << r.out;
  EXPECT_NE(slurp(d + "/heldout.md").find("| **all** | 1 | 0.1 |"), std::string::npos) << slurp(d + "/heldout.md");
  EXPECT_FALSE(cv::imread(d + "/pics/samples.png").empty());
  EXPECT_FALSE(cv::imread(d + "/pics/interpolation.png").empty());
  std::ofstream(d + "/losses.csv") << "step,train_loss,validation_loss\n250,1.5,2\n500,0.9,1.2\n";
  const ToolRun p = vmp("plot " + d + "/losses.csv -o " + d + "/losses.png --y-label loss");
  ASSERT_EQ(p.rc, 0) << p.err;
  EXPECT_NE(p.out.find("2 series, 4 points (log y)"), std::string::npos) << p.out;
  EXPECT_EQ(cv::imread(d + "/losses.png").cols, 900);
  const struct {
    std::string args, message, output;
  } cases[] = {
      {"eval --dataset " + d + "/root -q --report " + d + "/x.md", "is '" + d + "/root' a folder `vmp dataset` made?", d + "/x.md"},
      {"eval --dataset " + d + "/ds --split train --model " + model() + " -q --report " + d + "/y.md", "no clips in its 'train' split",
       d + "/y.md"},
      {"eval " + kWalk + " " + kWalk + " --dataset " + d + "/ds -q", "give no PRED or GT with it", ""},
      {"eval " + kWalk, "give PRED and GT", ""},
      {"plot " + d + "/losses.csv -o " + d + "/l.jpg", "must end in .png", d + "/l.jpg"},
      {"plot " + d + "/nothing.csv -o " + d + "/l.png", "cannot be read", d + "/l.png"},
  };
  for (const auto& c : cases) expect_clear_error(c.args, c.message, c.output);
}

// BlazePose on the bundled real clip: every frame has the woman, 33 named points in pixels inside
// the frame and world points in metres; its bad inputs are clear errors.
TEST_F(VmpTool, LandmarksOnARealClip) {
  const std::string clip = std::string(VMP_SOURCE_DIR) + "/vmp/data/video/pose_squats.mp4";
  const std::string out = dir() + "/squats.json";
  const ToolRun r = vmp("landmarks " + clip + " -o " + out + " --model lite --max-frames 4 -q");
  ASSERT_EQ(r.rc, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(slurp(out));
  EXPECT_EQ(j["format"], "vmp.landmarks/1");
  ASSERT_EQ(j["frames"].size(), 4u);
  EXPECT_EQ(j["names"][0], "nose");
  EXPECT_EQ(j["names"][32], "right_foot_index");
  for (const auto& f : j["frames"]) {
    ASSERT_TRUE(f["found"].get<bool>());
    ASSERT_EQ(f["landmarks"].size(), 33u);
    for (const auto& l : f["landmarks"]) {
      EXPECT_GT(l[0].get<double>(), 0);
      EXPECT_LT(l[0].get<double>(), 720);
      EXPECT_GT(l[1].get<double>(), 0);
      EXPECT_LT(l[1].get<double>(), 1280);
    }
    // The nose above the hips, in the picture and in the world (y down in both).
    EXPECT_LT(f["landmarks"][0][1].get<double>(), f["landmarks"][23][1].get<double>());
    EXPECT_LT(f["world"][0][1].get<double>(), f["world"][23][1].get<double>());
  }
  expect_clear_error("landmarks " + clip + " -o " + dir() + "/l.txt -q", "must end in .json", dir() + "/l.txt");
  expect_clear_error("landmarks " + clip + " -o " + dir() + "/l2.json --model " + dir() + "/none.safetensors -q", "none.safetensors",
                     dir() + "/l2.json");
  expect_clear_error("landmarks " + dir() + "/missing.mp4 -o " + dir() + "/l3.json -q", "does not exist", dir() + "/l3.json");
}

// vmp frames: the chosen frames of a real video, decoded here too, side by side at the asked height.
TEST_F(VmpTool, FramesPutTheChosenFramesSideBySide) {
  const std::string clip = std::string(VMP_SOURCE_DIR) + "/vmp/data/video/pose_squats.mp4";
  const std::string out = dir() + "/sheet.png";
  const ToolRun r = vmp("frames " + clip + " --at 40,0,64 --height 101 -o " + out);
  ASSERT_EQ(r.rc, 0) << r.err;
  const cv::Mat sheet = cv::imread(out, cv::IMREAD_COLOR);
  const int w = int(std::lround(720.0 * 101 / 1280));  // the clip is 720x1280
  ASSERT_EQ(sheet.rows, 101);
  ASSERT_EQ(sheet.cols, 3 * w);
  vmp::FrameSource source(clip);
  std::vector<cv::Mat> frames;
  for (cv::Mat f; source.read(f);) frames.push_back(f.clone());
  ASSERT_EQ(frames.size(), 65u);
  const int order[3] = {40, 0, 64};
  for (int i = 0; i < 3; ++i) {
    cv::Mat want;
    cv::resize(frames[size_t(order[i])], want, cv::Size(w, 101), 0, 0, cv::INTER_AREA);
    EXPECT_LT(cv::norm(sheet(cv::Rect(i * w, 0, w, 101)), want, cv::NORM_L1) / want.total(), 1.0) << "frame " << order[i];
  }
  // Another frame differs: the picture is of the asked frames.
  cv::Mat other;
  cv::resize(frames[20], other, cv::Size(w, 101), 0, 0, cv::INTER_AREA);
  EXPECT_GT(cv::norm(sheet(cv::Rect(0, 0, w, 101)), other, cv::NORM_L1) / other.total(), 5.0);
  expect_clear_error("frames " + clip + " --at 65 -o " + dir() + "/f2.png", "has 65 frames", dir() + "/f2.png");
  expect_clear_error("frames " + clip + " --at 1 -o " + dir() + "/f3.jpg", "must end in .png", dir() + "/f3.jpg");
  expect_clear_error("frames " + dir() + "/missing.mp4 --at 1 -o " + dir() + "/f4.png", "does not exist", dir() + "/f4.png");
}

// The default capture (BlazePose tracked, the shipped landmark lifter, the prior's generator) on the bundled
// real clip: a pose in every frame, the video's frames and rate kept, and the captured skeleton's 12 points
// that BlazePose shares with SMPL, projected into the frame, near MediaPipe's own landmarks for the clip
// (vmp/data/video/pose_squats.full.json: another project's expected outputs, not ours). The bound is loose:
// the lifter places SMPL's joints, which sit elsewhere than BlazePose's points (hips most), and smooths.
TEST_F(VmpTool, CaptureOfARealPersonWithTheShippedLandmarkModel) {
  const std::string clip = std::string(VMP_SOURCE_DIR) + "/vmp/data/video/pose_squats.mp4";
  const std::string out = dir() + "/squats";
  const ToolRun r = vmp("capture " + clip + " -o " + out + " -q");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("person: BlazePose (full) found a pose in 65 of 65 frames"), std::string::npos) << r.out;
  const nlohmann::json j = nlohmann::json::parse(slurp(out + "/motion.json"));
  ASSERT_EQ(j["frames"], 65);
  EXPECT_DOUBLE_EQ(j["fps"].get<double>(), 5.0);
  EXPECT_NE(j["person_boxes"].get<std::string>().find("BlazePose"), std::string::npos);
  const nlohmann::json want = nlohmann::json::parse(slurp(std::string(VMP_SOURCE_DIR) + "/vmp/data/video/pose_squats.full.json"));
  const int pairs[12][2] = {{23, 1}, {24, 2}, {25, 4}, {26, 5}, {27, 7}, {28, 8}, {11, 16}, {12, 17}, {13, 18}, {14, 19}, {15, 20}, {16, 21}};
  double error = 0;
  for (size_t t = 0; t < 65; ++t)
    for (const auto& p : pairs) {
      const auto& got = j["per_frame"][t]["joints_2d"][size_t(p[1])];
      error += std::hypot(got[0].get<double>() - want[t][size_t(p[0])][0].get<double>(),
                          got[1].get<double>() - want[t][size_t(p[0])][1].get<double>());
    }
  // The shipped model: 42.9 px (most of it wrists and elbows); a lifter after 20 training steps: 640 px.
  EXPECT_LT(error / (65 * 12), 100.0) << "the captured skeleton is far from the person";
  expect_clear_error("capture " + clip + " -o " + dir() + "/b1 --boxes " + dir() + "/none.json -q", "person boxes are for the image",
                     dir() + "/b1");
}

TEST_F(VmpTool, BadInputsAreClearErrorsAndLeaveNothing) {
  const std::string d = dir() + "/bad";
  fs::create_directories(d);
  std::ofstream(d + "/text.mp4") << "this is not a video\n";
  {  // a video with a header and no frames
    cv::VideoWriter w(d + "/empty.avi", cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25, cv::Size(64, 48));
  }
  fs::create_directories(d + "/truncated");
  for (const char* f : {"motion_encoder.safetensors", "video_encoder.safetensors", "body.safetensors"})
    fs::copy_file(model() + "/" + f, d + "/truncated/" + f, fs::copy_options::overwrite_existing);
  const std::string gen = slurp(model() + "/motion_generator.safetensors");
  std::ofstream(d + "/truncated/motion_generator.safetensors", std::ios::binary) << gen.substr(0, gen.size() / 2);
  fs::create_directories(d + "/no_frames");

  const std::string m = " --model " + model() + " -q";
  const struct {
    std::string args, message, output;
  } cases[] = {
      {"capture " + d + "/missing.mp4 -o " + d + "/o1" + m, "does not exist", d + "/o1"},
      {"capture " + d + "/empty.avi -o " + d + "/o2" + m, "has no frames", d + "/o2"},
      {"capture " + d + "/text.mp4 -o " + d + "/o3" + m, "is not a video OpenCV/FFmpeg can decode", d + "/o3"},
      {"capture " + d + "/no_frames -o " + d + "/o4" + m, "is a folder with no .png, .jpg or .bmp frames", d + "/o4"},
      {"capture " + video() + " -o " + d + "/o5 --model " + d + "/truncated -q", "motion_generator.safetensors", d + "/o5"},
      {"capture " + video() + " -o " + d + "/o6 --model " + d + "/nowhere -q", "model folder '" + d + "/nowhere' does not exist", d + "/o6"},
      {"rectify " + d + "/text.mp4 -o " + d + "/r.npz" + m, "not a motion file vmp reads", d + "/r.npz"},
      {"rectify " + kWalk + " -o " + d + "/r.json" + m, "must end in .npz", d + "/r.json"},
      {"capture " + video() + " -o " + d + "/o7 --boxes " + d + "/text.mp4" + m, ": not valid JSON", d + "/o7"},
      {"render " + kWalk + " -o " + d + "/y.avi --yaw 30x --seconds 0.1 -q", "--yaw takes degrees or auto, not '30x'", d + "/y.avi"},
  };
  for (const auto& c : cases) expect_clear_error(c.args, c.message, c.output);
  EXPECT_FALSE(has_partial_files(d));
  // Nothing to capture, or batch options that do not fit together.
  const struct {
    std::string args, message;
  } usage[] = {
      {"capture", "capture needs a video (or a folder of frames), or --manifest"},
      {"capture " + video() + " --shard 0/2" + m, "--shard splits a --manifest"},
      {"capture --manifest " + d + " --boxes b.json" + m, "--boxes holds one video's boxes"},
      {"capture " + video() + " --manifest " + d + m, "either a video or --manifest"},
      {"capture --manifest " + d + "/none.txt -o " + d + "/o8" + m, "cannot read the manifest"},
  };
  for (const auto& c : usage) {
    const ToolRun r = vmp(c.args);
    EXPECT_EQ(r.rc, 1) << c.args;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
  }
  EXPECT_FALSE(fs::exists(d + "/o8"));
}

}  // namespace
