// SPDX-License-Identifier: MIT
// Where the person is in each frame, and the model's view of them: OpenCV's built-in HOG people
// detector (or a box file), one person followed through the video, the gaps filled and the boxes
// smoothed over time; then a square crop with context around each box, resized to the model's input
// and normalised as the video encoder expects.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/objdetect.hpp>

#include "vmp/io/box_file.h"

namespace vmp {

class PersonDetector {
 public:
  PersonDetector();
  // The detection most likely to be the person followed: overlapping `previous` most, else (at the
  // start, or after losing them) the most confident, larger breaking ties. None: nobody found.
  std::optional<Box> detect(const cv::Mat& bgr, const std::optional<Box>& previous);

 private:
  cv::HOGDescriptor hog_;
};

struct PersonTrack {
  std::vector<Box> boxes;   // one per frame, filled and smoothed
  std::vector<bool> found;  // whether a box was detected / given for the frame
  size_t missing() const;
};

// Gaps filled by linear interpolation (held at the ends), then a moving average over
// 2 * smooth_radius + 1 frames. With no box at all every frame gets `fallback`.
PersonTrack fill_and_smooth(const std::vector<std::optional<Box>>& raw, int smooth_radius, const Box& fallback);

// The square of side context * max(w, h) centred on the box: its pixel size and origin.
struct CropWindow {
  float x0 = 0, y0 = 0, side = 1;
};
CropWindow crop_window(const Box& b, float context);

// The crop resized to size x size (outside the frame: black), as normalised RGB [size, size, 3]
// appended to `out` (ImageNet mean and std, as kernels::image_to_tensor_ref).
void append_crop(const cv::Mat& bgr, const CropWindow& c, int size, std::vector<float>& out);

// "3-7, 12, 20-21": frame ranges for reports.
std::string frame_ranges(const std::vector<bool>& found);

}  // namespace vmp
