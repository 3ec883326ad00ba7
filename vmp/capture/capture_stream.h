// SPDX-License-Identifier: MIT
// Live capture: frames pushed one at a time (a camera, a stream, a pipe), motion given back for the
// frames that are final, with the landmark lifter (video encoder kind "landmarks"). BlazePose runs on
// every frame as it arrives; the landmark tracks are resampled to the prior's 25 Hz by the frames'
// timestamps (linearly between the two frames around each tick, so uneven timestamps and dropped
// frames are interpolated across); the lifter and the generator run on each window of W ticks as soon
// as it is complete, and the windows are blended as batch capture blends them (capture_pipeline.h,
// the same code). A frame is final once no later window can hold it: a frame waits for the window
// that completes W ticks after its own start, so the latency is about (W + 1) / 25 s plus the
// computing (latency_s()). Unlike batch capture, which looks at the whole video before it writes
// anything, the upright world (the camera's tilt) and the body's betas are fixed from the windows done
// when the first frames become final; for frames pushed with the timestamps of a video file the
// motion otherwise equals batch capture's (the test checks it).
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "vmp/capture/capture_pipeline.h"
#include "vmp/motion/clip_windows.h"

namespace vmp {

struct StreamFrame {
  size_t index = 0;      // the order it was pushed in (skipped frames are not counted)
  double seconds = 0;    // its timestamp
  bool found = false;    // BlazePose found the person in it (else the nearest frame's landmarks were used)
  bool provisional = false;  // from CaptureStream::provisional(): not final yet
  std::vector<float> features;    // [157]: the motion in the upright world (trans relative to the first frame)
  std::array<float, 3> cam{};     // weak-perspective camera in its crop
  std::array<float, 72> joints{}; // posed SMPL joints, metres, upright world
  std::array<float, 48> joints_2d{};  // projected into the frame, pixels
  landmarks::FramePose pose;      // BlazePose's own result on it
  CropWindow crop;                // the landmarks' box the projection uses
};

class CaptureStream {
 public:
  // Throws engine::Error for a model without a landmark lifter, or bad window sizes (as capture_video).
  // settle_windows: how many windows are done before the world (the camera's tilt) and the body's betas
  // are fixed and the first frames come out; more make the first frames wait longer and bring the
  // motion closer to batch capture's, which takes them from the whole video.
  CaptureStream(Model& model, const CaptureOptions& options, uint32_t settle_windows = kSettleWindows);
  static constexpr uint32_t kSettleWindows = 4;
  ~CaptureStream();
  // One BGR 8-bit frame taken at `seconds`. The frames that became final, in order. A frame whose
  // timestamp is not after the previous one's is skipped (counted in skipped()): a live source may
  // repeat or reorder one. Throws engine::Error for an empty frame, one of another size than the
  // first, or a push after finish().
  std::vector<StreamFrame> push(const cv::Mat& bgr, double seconds);
  // The end of the stream: every frame not yet given back (the last windows run now). Throws
  // engine::Error when no frame had a person in it.
  std::vector<StreamFrame> finish();
  // The low-latency view: every frame pushed and not yet final, posed now from the windows so far and
  // one more ending on the newest frame (provisional = true). The same frames come back final later
  // (from push or finish), usually a little different. Costs one window's computing a call.
  std::vector<StreamFrame> provisional();

  uint32_t window() const { return window_; }
  uint32_t overlap() const { return overlap_; }
  // The longest a frame waits for its window at the model's rate, in seconds, computing not included;
  // the first frames wait first_latency_s(), for the windows that settle the world and the body.
  double latency_s() const;
  double first_latency_s() const;
  size_t frames_in() const;
  size_t frames_out() const { return given_; }
  size_t skipped() const { return skipped_; }
  // World -> camera (row-major), fixed when the first frames become final (identity before).
  const std::array<float, 9>& camera_rotation() const { return camera_rotation_; }

 private:
  struct Input;
  Model& model_;
  CaptureOptions options_;
  uint32_t settle_windows_ = 1;
  uint32_t window_ = 0, overlap_ = 0;
  std::unique_ptr<landmarks::PoseTracker> tracker_;
  std::vector<Input> frames_;
  long last_found_ = -1;       // the latest frame with a pose
  size_t resolved_ = 0;        // frames [0, resolved_) have their landmark features
  std::vector<float> ticks_;   // [ticks, the lifter's floats a frame] at the model's rate
  size_t next_window_ = 0;     // the next regular window's index
  std::unique_ptr<WindowBlender> blend_;
  geo::Vec up_{0.0};
  bool world_fixed_ = false, finished_ = false;
  std::vector<float> betas_;
  geo::Mat camera_from_world_{1.0};
  std::array<float, 9> camera_rotation_{1, 0, 0, 0, 1, 0, 0, 0, 1};
  size_t given_ = 0, skipped_ = 0;
  int width_ = 0, height_ = 0;

  void resolve(size_t upto, long from_before, long from_after);
  void make_ticks();
  void run_window(uint32_t first, uint32_t length);
  std::vector<StreamFrame> give(size_t final_ticks, bool at_end);
  std::vector<StreamFrame> frames_from(const WindowBlender& blend, size_t final_ticks, bool all, const geo::Vec& up,
                                       bool provisional);
};

}  // namespace vmp
