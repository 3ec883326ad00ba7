// SPDX-License-Identifier: MIT
// vmp capture --live SOURCE -o OUT/: live capture (vmp/capture/capture_stream.h) from standard input
// (raw BGR24 frames), a V4L2 camera, a stream URL or a video file; the files rewritten as frames become
// final and on Ctrl-C, each atomically, so that OUT always holds a complete capture of what is final.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <optional>

#include <opencv2/videoio.hpp>

#include "engine/error.h"
#include "vmp/capture/capture_stream.h"
#include "vmp/cli/capture_files.h"
#include "vmp/landmarks/landmark_features.h"
#include "vmp/motion/clips.h"

namespace vmp::cli {

namespace {

volatile std::sig_atomic_t g_interrupted = 0;

extern "C" void on_interrupt(int) { g_interrupted = 1; }

// SIGINT and SIGTERM end the stream instead of the process (no SA_RESTART: a blocked read returns).
struct InterruptGuard {
  struct sigaction old_int {}, old_term {};
  InterruptGuard() {
    g_interrupted = 0;
    struct sigaction sa {};
    sa.sa_handler = on_interrupt;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
  }
  ~InterruptGuard() {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
  }
};

std::pair<int, int> parse_size(const std::string& s) {
  int w = 0, h = 0;
  char tail = 0;
  if (std::sscanf(s.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w <= 0 || h <= 0 || w > 16384 || h > 16384)
    VMP_FAIL("--size must be WIDTHxHEIGHT in pixels (e.g. 1280x720), not '" + s + "'");
  return {w, h};
}

// Frames with their timestamps: raw BGR24 on standard input (at --fps), or whatever OpenCV opens (its
// timestamps where it gives increasing ones, else the clock).
class LiveSource {
 public:
  explicit LiveSource(const CaptureArgs& a) {
    if (a.input == "-") {
      if (a.size.empty()) VMP_FAIL("--live - reads raw BGR24 frames from standard input: give their --size WIDTHxHEIGHT");
      if (!(a.capture.folder_fps > 0)) VMP_FAIL("--fps must be positive");
      std::tie(width_, height_) = parse_size(a.size);
      fps_ = a.capture.folder_fps;
      stdin_ = true;
      return;
    }
    if (!a.size.empty()) VMP_FAIL("--size is for raw frames on standard input (--live -)");
    if (!video_.open(a.input)) VMP_FAIL("cannot open the live source '" + a.input + "' (a V4L2 device, a URL or a video file)");
    width_ = int(video_.get(cv::CAP_PROP_FRAME_WIDTH));
    height_ = int(video_.get(cv::CAP_PROP_FRAME_HEIGHT));
    const double fps = video_.get(cv::CAP_PROP_FPS);
    fps_ = fps > 0 && fps < 1000 ? fps : 25;
  }
  // The next frame and its time in seconds; false at the end of the stream (or an interrupted read).
  bool read(cv::Mat& frame, double& seconds) {
    if (stdin_) {
      frame.create(height_, width_, CV_8UC3);
      const size_t bytes = size_t(width_) * height_ * 3;
      size_t got = 0;
      while (got < bytes) {
        const ssize_t n = ::read(STDIN_FILENO, frame.data + got, bytes - got);
        if (n <= 0) break;  // the end, an error, or an interrupt
        got += size_t(n);
      }
      if (got == 0) return false;
      if (got < bytes) {
        std::fprintf(stderr, "vmp: the stream ended inside a frame (%zu of %zu bytes): that frame is left out\n", got, bytes);
        return false;
      }
      seconds = double(count_++) / fps_;
      return true;
    }
    if (!video_.read(frame) || frame.empty()) return false;
    const double ms = video_.get(cv::CAP_PROP_POS_MSEC);
    const double clock = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    // A file's or stream's own timestamps where they increase; a camera without them: the clock.
    seconds = ms > last_ms_ ? ms / 1000 : clock;
    if (ms > last_ms_) last_ms_ = ms;
    ++count_;
    return true;
  }
  double fps() const { return fps_; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  bool stdin_ = false;
  cv::VideoCapture video_;
  int width_ = 0, height_ = 0;
  double fps_ = 25, last_ms_ = -1;
  size_t count_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

// The final frames so far as a capture (VideoMotion), for the files.
VideoMotion as_capture(const std::vector<StreamFrame>& frames, const CaptureStream& stream, const LiveSource& src) {
  VideoMotion r;
  const uint32_t T = uint32_t(frames.size());
  std::vector<float> features;
  for (const StreamFrame& f : frames) {
    features.insert(features.end(), f.features.begin(), f.features.end());
    r.cam.insert(r.cam.end(), f.cam.begin(), f.cam.end());
    r.joints.insert(r.joints.end(), f.joints.begin(), f.joints.end());
    r.joints_2d.insert(r.joints_2d.end(), f.joints_2d.begin(), f.joints_2d.end());
    r.crops.push_back(f.crop);
    r.track.boxes.push_back({f.crop.x0, f.crop.y0, f.crop.side, f.crop.side});
    r.track.found.push_back(f.found);
    r.poses.push_back(f.pose);
  }
  r.motion = motion_from_features(features, T, src.fps());
  r.features = std::move(features);
  r.camera_rotation = stream.camera_rotation();
  r.width = src.width(), r.height = src.height();
  r.window = stream.window(), r.overlap = stream.overlap();
  return r;
}

}  // namespace

int run_live(CaptureArgs& a) {
  if (a.input.empty()) VMP_FAIL("--live needs a SOURCE: '-' for raw frames on standard input, a V4L2 device, a URL or a file");
  if (!a.overlay.empty()) VMP_FAIL("--overlay is not written in live capture");
  check_output_folder(a.out);
  LiveSource src(a);
  auto device = open_device(a.common);
  std::string weights;
  auto model = open_capture_model(*device, a, &weights);
  if (model->video_config().kind != "landmarks")
    VMP_FAIL("live capture needs the landmark capture model (the default); '" + a.common.model + "' is an image model");
  CaptureOptions options = a.capture;
  options.blazepose = blazepose_options(a.landmark_model);
  options.blazepose.average_mirrored_crop = a.mirrored_crop;
  CaptureStream stream(*model, options);
  std::fprintf(stderr, "vmp: live capture of %s: a frame is final about %.2f s after it arrives (the first ones %.2f s), "
                       "computing not included; Ctrl-C ends it and keeps what is final\n",
               a.input.c_str(), stream.latency_s(), stream.first_latency_s());

  InterruptGuard interrupts;
  std::vector<StreamFrame> final_frames;
  std::vector<double> waits;  // per final frame: seconds from its arrival to its pose (wall clock)
  std::vector<std::chrono::steady_clock::time_point> arrived;
  const auto start = std::chrono::steady_clock::now();
  auto last_flush = start, last_status = start;
  double flush_every = a.flush_s;
  std::vector<std::string> files;
  const bool tty = isatty(STDERR_FILENO) != 0;
  auto take = [&](std::vector<StreamFrame>&& out) {
    const auto now = std::chrono::steady_clock::now();
    for (StreamFrame& f : out) {
      waits.push_back(std::chrono::duration<double>(now - arrived[f.index]).count());
      final_frames.push_back(std::move(f));
    }
  };
  // Returns the seconds the files took to write (what grows with the capture's length).
  auto flush = [&](bool at_end) -> double {
    std::vector<StreamFrame> early;
    if (a.provisional && !at_end) early = stream.provisional();
    if (final_frames.empty() && early.empty()) return 0;
    nlohmann::json extra = {{"live", {{"source", a.input}, {"complete", at_end}, {"frames_in", stream.frames_in()},
                                      {"skipped", stream.skipped()}, {"final_frames", final_frames.size()},
                                      {"provisional_frames", early.size()},
                                      {"note", "frames from final_frames on are provisional: posed before their last "
                                               "window, they change when it completes"}}}};
    std::vector<StreamFrame> frames = final_frames;
    frames.insert(frames.end(), early.begin(), early.end());
    VideoMotion r = as_capture(frames, stream, src);
    const auto started = std::chrono::steady_clock::now();
    files = write_capture_files(*model, a, a.input, r, weights, a.out, extra);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  };
  cv::Mat frame;
  double seconds = 0;
  while (!g_interrupted && src.read(frame, seconds)) {
    arrived.push_back(std::chrono::steady_clock::now());
    take(stream.push(frame, seconds));
    if (stream.frames_in() < arrived.size()) arrived.pop_back();  // a skipped frame: no slot
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_flush).count() >= flush_every) {
      // Every rewrite writes the whole capture so far: a long session spaces them out so that writing
      // takes at most a tenth of the time, instead of growing to fill it.
      flush_every = std::max(a.flush_s, 10 * flush(false));
      last_flush = std::chrono::steady_clock::now();
    }
    if (!a.common.quiet && std::chrono::duration<double>(now - last_status).count() >= (tty ? 0.5 : 5.0)) {
      const double elapsed = std::chrono::duration<double>(now - start).count();
      std::fprintf(stderr, "%slive: %zu frames in, %zu final, the last final one waited %.2f s, %.1f frames/s%s",
                   tty ? "\r" : "", stream.frames_in(), final_frames.size(), waits.empty() ? 0.0 : waits.back(),
                   stream.frames_in() / elapsed, tty ? "   " : "\n");
      last_status = now;
    }
  }
  if (tty && !a.common.quiet) std::fputc('\n', stderr);
  const bool interrupted = g_interrupted != 0;
  if (stream.frames_in() == 0) VMP_FAIL("the live source '" + a.input + "' gave no frames");
  take(stream.finish());
  flush(true);
  check_validation(*device);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::vector<double> sorted = waits;
  std::sort(sorted.begin(), sorted.end());
  std::printf("live capture %s: %zu frames in (%zu skipped), %zu final, %.1f s, %.2f frames/s; a frame's wait from "
              "arrival to its final pose: median %.2f s, most %.2f s%s\n",
              interrupted ? "interrupted" : "ended", stream.frames_in(), stream.skipped(), final_frames.size(), elapsed,
              stream.frames_in() / elapsed, sorted.empty() ? 0.0 : sorted[sorted.size() / 2], sorted.empty() ? 0.0 : sorted.back(),
              interrupted ? " (the frames after the interrupt were not read)" : "");
  print_weights_note(weights);
  for (const std::string& p : files) std::printf("  wrote %s (%s)\n", p.c_str(), size_of(p).c_str());
  return 0;
}

}  // namespace vmp::cli
