// SPDX-License-Identifier: MIT
// Frames in: a video file (whatever Debian's OpenCV + FFmpeg decode) or a folder of images (.png,
// .jpg, .jpeg, .bmp, in name order); frames out: a video file written atomically. Errors name the
// file and what is wrong: missing, not decodable as video, no frames, frames of differing sizes.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "vmp/io/atomic_file.h"

namespace vmp {

// A file name's extension in lower case, with its dot (".mp4"); "" for none.
std::string lower_extension(const std::string& path);

class FrameSource {
 public:
  // folder_fps: the frame rate given to a folder of images (a video carries its own).
  explicit FrameSource(const std::string& path, double folder_fps = 25);
  // Frames already in memory (8-bit BGR, all of one size; the Mats are shared, not copied).
  FrameSource(std::vector<cv::Mat> frames, double fps);
  // The next frame, BGR 8-bit; false at the end. Throws on a frame that cannot be read.
  bool read(cv::Mat& bgr);
  void rewind();
  double fps() const { return fps_; }
  int width() const { return width_; }
  int height() const { return height_; }
  size_t frames_hint() const { return hint_; }  // what the container says (0: unknown); reading counts for real
  const std::string& path() const { return path_; }

 private:
  void open();
  std::string path_;
  std::vector<std::string> images_;  // a folder's files
  std::vector<cv::Mat> memory_;      // or frames in memory; both empty for a video
  size_t next_ = 0;
  cv::VideoCapture video_;
  double fps_ = 25;
  int width_ = 0, height_ = 0;
  size_t hint_ = 0;
};

// Whether VideoSink writes this name: .mp4 / .m4v / .mov (MPEG-4 part 2) or .avi (Motion JPEG), any case.
bool is_video_file_name(const std::string& path);

// Writes BGR frames to a video (.mp4: MPEG-4 part 2, .avi: Motion JPEG) under a temporary name;
// finish() closes and renames it, destruction without finish() removes it.
class VideoSink {
 public:
  VideoSink(const std::string& path, double fps, int width, int height);
  void write(const cv::Mat& bgr);
  void finish();

 private:
  PendingFile file_;
  cv::VideoWriter writer_;
  int width_, height_;
  size_t written_ = 0;
};

}  // namespace vmp
