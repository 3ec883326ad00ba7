// SPDX-License-Identifier: MIT
// The steps of landmark capture that batch capture (capture_pipeline.h) and live capture
// (capture_stream.h) share, so that the two give the same motion for the same frames.
#pragma once
#include <cstdint>
#include <vector>

#include "vmp/capture/person_track.h"
#include "vmp/landmarks/landmark_features.h"
#include "vmp/math/geometry.h"
#include "vmp/model/model.h"
#include "vmp/motion/clips.h"

namespace vmp {
struct CaptureOptions;
struct ImagePointFitOptions;
}

namespace vmp::capture_detail {

constexpr uint32_t kWidth = kMotionFeatures + 3;  // blended per frame: the motion and the camera
constexpr double kModelFps = 25;                  // the rate the prior (and so the landmark lifter) was trained at

// Rows of `width` floats sampled at `from` Hz, linearly interpolated at `to` Hz: `count` rows (0: every
// sample time within the input's span). The same rate gives the rows unchanged.
std::vector<float> resample_rows(const std::vector<float>& rows, size_t width, double from, double to, size_t count = 0);

struct WindowSizes {
  uint32_t window = 0, overlap = 0;
};
// The window and overlap capture runs with: the options', else the encoder's longest window and a
// quarter of it; an error names what does not fit the encoder.
WindowSizes window_sizes(const CaptureOptions& options, const VideoEncoderConfig& vc);

// Fails unless the lifter reads as many landmarks a frame as BlazePose gives.
void check_lifter_landmarks(const VideoEncoderConfig& vc);

// Which frame lends frame t its landmarks when t has no pose: the nearest with one, `before` or
// `after` it (-1: none), the earlier on a tie.
long nearest_source(long t, long before, long after);

// One frame's lifter input: `pose`'s landmark features in its landmarks' box, written to `features`
// (kBodyLandmarks * kLandmarkFeatures floats); returns that box as the frame's crop.
CropWindow landmark_input(const landmarks::FramePose& pose, float* features);

// One window's input: `length` rows of F floats from row `first` of `rows`, zeros up to W rows.
std::vector<float> window_inputs(const std::vector<float>& rows, size_t F, uint32_t first, uint32_t length, uint32_t W);

// Whether a window's clip rotation and its mirror image's, mirrored back (F R F, F = diag(-1, 1, 1)), are
// within 90 degrees of each other (6D each): where they are not, capture_window keeps the window's own.
bool mirror_agrees(const float* orient, const float* mirrored_orient);

// One window through the video encoder and the generator: `inputs` [W, the encoder's floats a frame]
// of which the first `length` are real; rows [length, kWidth] (the motion in the camera frame, then
// the camera); `up` gains the prior's up in the camera frame, weighted by the length. With
// `mirror_average` (the landmark lifter only) the window also goes through as its mirror image, in the
// same batch, and the rows are the mean of the two, the mirrored one mirrored back (mirror_features;
// the camera's cx and the up's x negated), where the two agree (mirror_agrees).
// With `fit` (iterations > 0; the landmark lifter only) each pass's latent, clip rotation and camera are
// fitted to BlazePose's image points first (vmp/capture/image_point_fit.h).
std::vector<float> capture_window(Model& model, const std::vector<float>& inputs, uint32_t length, uint32_t W, geo::Vec& up,
                                  bool mirror_average, const ImagePointFitOptions* fit = nullptr);

// The mean of the betas of T blended rows [T, kWidth]: one body for the whole capture.
std::vector<float> mean_betas(const std::vector<float>& rows, uint32_t T);

// Blended rows [T, kWidth] in the camera frame -> the motion features in the upright world (with the
// given betas), the camera, the posed joints and their projection into the frames' crops.
void finish_frames(Model& model, const std::vector<float>& rows, uint32_t T, const float* betas, const geo::Mat& camera_from_world,
                   const std::vector<CropWindow>& crops, std::vector<float>& features, std::vector<float>& cam,
                   std::vector<float>& joints, std::vector<float>& joints_2d);

}  // namespace vmp::capture_detail
