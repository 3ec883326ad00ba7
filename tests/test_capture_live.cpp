// SPDX-License-Identifier: MIT
// `vmp capture --live -` end to end: raw BGR24 frames piped into the tool's standard input (as ffmpeg
// -f rawvideo -pix_fmt bgr24 - gives them) with the shipped capture model: the files hold every frame,
// close to batch capture of the same frames; and Ctrl-C while the stream still runs keeps everything
// final, in complete files.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "tests/kernel_check.h"
#include "tests/skip.h"
#include "vmp/body/synthetic_body.h"
#include "vmp/capture/capture_pipeline.h"
#include "vmp/model/model_folder.h"
#include "vmp/motion/clips.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kSquats = std::string(VMP_SOURCE_DIR) + "/vmp/data/video/pose_squats.mp4";

std::vector<cv::Mat> squat_frames(size_t most, double* fps) {
  vmp::FrameSource src(kSquats);
  *fps = src.fps();
  std::vector<cv::Mat> out;
  for (cv::Mat f; out.size() < most && src.read(f);) out.push_back(f.clone());
  return out;
}

// `vmp capture --live - ...` with its standard input the write end returned; its pid in *pid.
int start_live(const std::string& out, const cv::Mat& like, double fps, const char* flush, pid_t* pid, bool provisional = false) {
  int fds[2];
  if (pipe(fds) != 0) return -1;
  *pid = fork();
  if (*pid == 0) {
    dup2(fds[0], STDIN_FILENO);
    close(fds[0]), close(fds[1]);
    const std::string size = std::to_string(like.cols) + "x" + std::to_string(like.rows), rate = std::to_string(fps);
    execl(VMP_TOOL, VMP_TOOL, "capture", "--live", "-", "--size", size.c_str(), "--fps", rate.c_str(), "--flush", flush, "-o",
          out.c_str(), "-q", provisional ? "--provisional" : nullptr, static_cast<char*>(nullptr));
    _exit(127);
  }
  close(fds[0]);
  signal(SIGPIPE, SIG_IGN);
  return fds[1];
}

bool write_frame(int fd, const cv::Mat& f) {
  const size_t bytes = f.total() * 3;
  for (size_t done = 0; done < bytes;) {
    const ssize_t n = write(fd, f.data + done, bytes - done);
    if (n <= 0) return false;
    done += size_t(n);
  }
  return true;
}

json read_json(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

bool has_partial_files(const std::string& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".partial-") != std::string::npos) return true;
  return false;
}

class CaptureLive : public vmp_test::DeviceTest {};

TEST_F(CaptureLive, StandardInputGivesEveryFrameAsBatchCaptureDoes) {
  double fps = 0;
  const std::vector<cv::Mat> frames = squat_frames(40, &fps);
  const std::string out = testing::TempDir() + "/vmp_live_stdin";
  fs::remove_all(out);
  pid_t pid = 0;
  const int fd = start_live(out, frames[0], fps, "2", &pid);
  ASSERT_GE(fd, 0);
  for (const cv::Mat& f : frames) ASSERT_TRUE(write_frame(fd, f));
  close(fd);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  const json doc = read_json(out + "/motion.json");
  ASSERT_EQ(doc["frames"], frames.size());
  EXPECT_EQ(doc["live"]["complete"], true);
  EXPECT_EQ(vmp::load_motion(out + "/motion.npz", vmp::make_synthetic_body().model).frames, frames.size());

  // Batch capture of the same frames, through the library.
  ASSERT_FALSE(vmp::shipped_capture_folder().empty());
  std::unique_ptr<vmp::Model> model = vmp::open_model(dev(), vmp::shipped_capture_folder(), "", "", nullptr);
  model->set_body(std::make_shared<vmp::BodyModel>(vmp::make_synthetic_body().model));
  vmp::CaptureOptions o;
  o.blazepose.landmark_weights = vmp::shipped_landmarks_folder() + "/pose_landmark_full.safetensors";
  o.blazepose.detector_weights = vmp::shipped_landmarks_folder() + "/pose_detection.safetensors";
  o.blazepose.average_mirrored_crop = true;  // as vmp capture runs it by default
  vmp::FrameSource memory(frames, fps);
  const vmp::VideoMotion batch = vmp::capture_video(*model, memory, o);
  double px = 0;
  for (size_t t = 0; t < frames.size(); ++t)
    for (int j = 0; j < 24; ++j) {
      const json& p = doc["per_frame"][t]["joints_2d"][j];
      px += std::hypot(p[0].get<double>() - batch.joints_2d[t * 48 + 2 * j], p[1].get<double>() - batch.joints_2d[t * 48 + 2 * j + 1]) /
            (24.0 * frames.size());
    }
  std::printf("live from standard input against batch capture of the same %zu frames: %.2f px\n", frames.size(), px);
  EXPECT_LT(px, 2.5);
}

// What the docs show: ffmpeg decodes the clip and pipes raw frames into the tool.
TEST_F(CaptureLive, FromAnFfmpegPipe) {
  if (std::system("command -v ffmpeg > /dev/null 2>&1") != 0)
    VMP_SKIP("ffmpeg", "the ffmpeg command is not installed (.ci/install-deps --with-blazepose)");
  double fps = 0;
  const std::vector<cv::Mat> frames = squat_frames(1000, &fps);
  const std::string out = testing::TempDir() + "/vmp_live_ffmpeg";
  fs::remove_all(out);
  const std::string size = std::to_string(frames[0].cols) + "x" + std::to_string(frames[0].rows);
  const std::string cmd = "ffmpeg -loglevel error -i " + kSquats + " -f rawvideo -pix_fmt bgr24 - | " + VMP_TOOL +
                          " capture --live - --size " + size + " --fps " + std::to_string(fps) + " -o " + out + " -q > " +
                          out + ".log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const json doc = read_json(out + "/motion.json");
  EXPECT_EQ(doc["frames"], frames.size()) << "every frame ffmpeg decoded";
  EXPECT_EQ(doc["live"]["complete"], true);
  EXPECT_EQ(doc["frames_without_person"].size(), 0u);
}

TEST_F(CaptureLive, CtrlCKeepsEverythingFinalInCompleteFiles) {
  double fps = 0;
  const std::vector<cv::Mat> frames = squat_frames(65, &fps);
  const std::string out = testing::TempDir() + "/vmp_live_interrupted";
  fs::remove_all(out);
  pid_t pid = 0;
  const int fd = start_live(out, frames[0], fps, "0.2", &pid, true);
  ASSERT_GE(fd, 0);
  for (const cv::Mat& f : frames) ASSERT_TRUE(write_frame(fd, f));
  // The pipe stays open (a camera that goes on): wait for files with final frames, then Ctrl-C.
  bool written = false;
  for (int i = 0; i < 1200 && !written; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    written = fs::exists(out + "/motion.json") && read_json(out + "/motion.json")["frames"].get<int>() >= 40;
  }
  ASSERT_TRUE(written) << "no motion.json with final frames while the stream ran";
  const json running = read_json(out + "/motion.json");
  EXPECT_EQ(running["live"]["complete"], false);
  EXPECT_EQ(running["frames"], running["live"]["final_frames"].get<int>() + running["live"]["provisional_frames"].get<int>())
      << "--provisional: the frames not final yet follow the final ones";
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  close(fd);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  const json doc = read_json(out + "/motion.json");
  EXPECT_EQ(doc["live"]["complete"], true);
  EXPECT_EQ(doc["frames"], frames.size()) << "every frame read before the interrupt is final and written";
  EXPECT_EQ(vmp::load_motion(out + "/motion.npz", vmp::make_synthetic_body().model).frames, frames.size());
  EXPECT_FALSE(has_partial_files(out));
}

}  // namespace
