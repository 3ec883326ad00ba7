// SPDX-License-Identifier: MIT
#include "vmp/capture/video_frames.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <thread>
#include <cctype>
#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "engine/error.h"

namespace vmp {
namespace fs = std::filesystem;

std::string lower_extension(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

FrameSource::FrameSource(const std::string& path, double folder_fps) : path_(path), fps_(folder_fps) {
  std::error_code ec;
  if (!fs::exists(path, ec)) VMP_FAIL("'" + path + "' does not exist");
  if (fs::is_directory(path, ec)) {
    for (const auto& e : fs::directory_iterator(path, ec)) {
      const std::string x = lower_extension(e.path().string());
      if (e.is_regular_file() && (x == ".png" || x == ".jpg" || x == ".jpeg" || x == ".bmp")) images_.push_back(e.path().string());
    }
    std::sort(images_.begin(), images_.end());
    if (images_.empty()) VMP_FAIL("'" + path + "' is a folder with no .png, .jpg or .bmp frames in it");
    const cv::Mat first = cv::imread(images_[0], cv::IMREAD_COLOR);
    if (first.empty()) VMP_FAIL("'" + images_[0] + "' cannot be read as an image");
    width_ = first.cols, height_ = first.rows;
    hint_ = images_.size();
    return;
  }
  if (!std::ifstream(path, std::ios::binary)) VMP_FAIL("'" + path + "' cannot be opened for reading");
  if (fs::file_size(path, ec) == 0) VMP_FAIL("'" + path + "' is empty");
  open();
  width_ = int(video_.get(cv::CAP_PROP_FRAME_WIDTH));
  height_ = int(video_.get(cv::CAP_PROP_FRAME_HEIGHT));
  const double fps = video_.get(cv::CAP_PROP_FPS);
  fps_ = fps > 0 && fps < 1000 ? fps : 25;
  const double n = video_.get(cv::CAP_PROP_FRAME_COUNT);
  hint_ = n > 0 ? size_t(n) : 0;
  if (width_ <= 0 || height_ <= 0) VMP_FAIL("'" + path + "' holds no video stream OpenCV can decode");
}

FrameSource::FrameSource(std::vector<cv::Mat> frames, double fps) : path_("(frames in memory)"), memory_(std::move(frames)), fps_(fps) {
  if (memory_.empty()) VMP_FAIL("no frames were given");
  if (!(fps > 0 && fps < 1000)) VMP_FAIL("the frame rate " + std::to_string(fps) + " is not usable");
  width_ = memory_[0].cols, height_ = memory_[0].rows;
  for (size_t i = 0; i < memory_.size(); ++i)
    if (memory_[i].type() != CV_8UC3 || memory_[i].cols != width_ || memory_[i].rows != height_ || width_ <= 0 || height_ <= 0)
      VMP_FAIL("frame " + std::to_string(i) + " is not 8-bit BGR of the first frame's size (" + std::to_string(width_) + "x" +
               std::to_string(height_) + ")");
  hint_ = memory_.size();
}

void FrameSource::open() {
  video_.release();
  if (!video_.open(path_, cv::CAP_FFMPEG))
    VMP_FAIL("'" + path_ + "' is not a video OpenCV/FFmpeg can decode (or a folder of frames)");
}

bool FrameSource::read(cv::Mat& bgr) {
  if (!memory_.empty()) {
    if (next_ >= memory_.size()) return false;
    bgr = memory_[next_++];
    return true;
  }
  if (!images_.empty()) {
    if (next_ >= images_.size()) return false;
    bgr = cv::imread(images_[next_], cv::IMREAD_COLOR);
    if (bgr.empty()) VMP_FAIL("'" + images_[next_] + "' cannot be read as an image");
    if (bgr.cols != width_ || bgr.rows != height_)
      VMP_FAIL("'" + images_[next_] + "' is " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) +
               ", the first frame is " + std::to_string(width_) + "x" + std::to_string(height_));
    ++next_;
    return true;
  }
  if (!video_.read(bgr) || bgr.empty()) return false;
  if (bgr.type() != CV_8UC3) VMP_FAIL("'" + path_ + "': frame " + std::to_string(next_) + " is not 8-bit colour");
  ++next_;
  return true;
}

void FrameSource::rewind() {
  next_ = 0;
  if (images_.empty() && memory_.empty()) open();
}

bool is_video_file_name(const std::string& path) {
  const std::string ext = lower_extension(path);
  return ext == ".mp4" || ext == ".m4v" || ext == ".mov" || ext == ".avi";
}

VideoSink::VideoSink(const std::string& path, double fps, int width, int height)
    : file_(path), width_(width), height_(height) {
  const std::string ext = lower_extension(path);
  int fourcc;
  if (ext == ".mp4" || ext == ".m4v" || ext == ".mov") {
    fourcc = cv::VideoWriter::fourcc('m', 'p', '4', 'v');
  } else if (ext == ".avi") {
    fourcc = cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
  } else {
    VMP_FAIL("'" + path + "': write videos as .mp4 or .avi");
  }
  if (!writer_.open(file_.temp(), cv::CAP_FFMPEG, fourcc, fps, cv::Size(width, height)))
    VMP_FAIL("cannot open '" + file_.temp() + "' for writing a video (OpenCV/FFmpeg refused it)");
}

void VideoSink::write(const cv::Mat& bgr) {
  if (bgr.cols != width_ || bgr.rows != height_) VMP_FAIL("VideoSink: a frame of the wrong size");
  // Fault injection for the interruption tests: a slow disk, so that a signal lands mid-file.
  static const long slow_ms = [] {
    const char* v = std::getenv("VMP_FAULT_SLOW_WRITES_MS");
    return v ? std::strtol(v, nullptr, 10) : 0L;
  }();
  if (slow_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(slow_ms));
  writer_.write(bgr);
  ++written_;
}

void VideoSink::finish() {
  writer_.release();
  if (written_ == 0) VMP_FAIL("'" + file_.path() + "': no frames were written");
  file_.commit();
}

}  // namespace vmp
