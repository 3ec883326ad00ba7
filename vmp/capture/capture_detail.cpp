// SPDX-License-Identifier: MIT
#include "vmp/capture/capture_detail.h"

#include <algorithm>
#include <cmath>

#include "engine/error.h"
#include "vmp/capture/capture_pipeline.h"
#include "vmp/capture/image_point_fit.h"
#include "vmp/math/rotations.h"
#include "vmp/motion/clips.h"

namespace vmp::capture_detail {

// Rows of `width` floats sampled at `from` Hz, linearly interpolated at `to` Hz: `count` rows (0: every
// sample time within the input's span). The same rate gives the rows unchanged.
std::vector<float> resample_rows(const std::vector<float>& rows, size_t width, double from, double to, size_t count) {
  const size_t n = rows.size() / width;
  if (n == 0) return {};
  if (count == 0) count = size_t(std::floor(double(n - 1) * to / from + 1e-9)) + 1;
  if (std::abs(from - to) < 1e-6 * to && count == n) return rows;
  std::vector<float> out(count * width);
  for (size_t k = 0; k < count; ++k) {
    const double p = std::min(double(n - 1), double(k) * from / to);
    const size_t a = size_t(p), b = std::min(n - 1, a + 1);
    const float w = float(p - double(a));
    for (size_t i = 0; i < width; ++i) out[k * width + i] = (1 - w) * rows[a * width + i] + w * rows[b * width + i];
  }
  return out;
}

WindowSizes window_sizes(const CaptureOptions& o, const VideoEncoderConfig& vc) {
  WindowSizes w;
  w.window = o.window ? o.window : vc.max_frames;
  if (w.window > vc.max_frames)
    VMP_FAIL("a window of " + std::to_string(w.window) + " frames; the video encoder takes at most " + std::to_string(vc.max_frames));
  w.overlap = o.overlap ? o.overlap : w.window / 4;
  if (w.overlap >= w.window)
    VMP_FAIL("the overlap (" + std::to_string(w.overlap) + ") must be smaller than the window (" + std::to_string(w.window) + ")");
  return w;
}

void check_lifter_landmarks(const VideoEncoderConfig& vc) {
  if (vc.landmarks != landmarks::kBodyLandmarks)
    VMP_FAIL("the video encoder reads " + std::to_string(vc.landmarks) + " landmarks a frame; BlazePose gives " +
             std::to_string(landmarks::kBodyLandmarks));
}

long nearest_source(long t, long before, long after) {
  if (before < 0) return after;
  if (after < 0) return before;
  return t - before <= after - t ? before : after;
}

CropWindow landmark_input(const landmarks::FramePose& pose, float* features) {
  const landmarks::LandmarkBox b = landmarks::landmark_box(pose);
  landmarks::landmark_features(pose, b, features);
  return {b.cx - b.side / 2, b.cy - b.side / 2, b.side};
}

std::vector<float> window_inputs(const std::vector<float>& rows, size_t F, uint32_t first, uint32_t length, uint32_t W) {
  std::vector<float> inputs(size_t(W) * F, 0.f);
  std::copy_n(rows.begin() + long(size_t(first) * F), size_t(length) * F, inputs.begin());
  return inputs;
}

std::vector<float> mean_betas(const std::vector<float>& rows, uint32_t T) {
  std::vector<float> betas(kMotionFeatures - 147);
  for (uint32_t k = 147; k < kMotionFeatures; ++k) {
    double mean = 0;
    for (uint32_t t = 0; t < T; ++t) mean += rows[size_t(t) * kWidth + k];
    betas[k - 147] = float(mean / T);
  }
  return betas;
}

bool mirror_agrees(const float* orient, const float* mirrored_orient) {
  float A[9], B[9];
  rot::rot6d_to_matrix(orient, A);
  rot::rot6d_to_matrix(mirrored_orient, B);
  const geo::Mat F = geo::rows({-1, 0, 0}, {0, 1, 0}, {0, 0, 1});
  const geo::Mat D = glm::transpose(geo::from_rows(A)) * F * geo::from_rows(B) * F;  // the turn from one to the other
  return (D[0][0] + D[1][1] + D[2][2] - 1) / 2 > 0;  // the cosine of its angle
}

std::vector<float> capture_window(Model& model, const std::vector<float>& inputs, uint32_t length, uint32_t W, geo::Vec& up,
                                  bool mirror_average, const ImagePointFitOptions* fit) {
  const uint32_t clips = mirror_average ? 2 : 1;
  const Clips clip{clips, W, std::vector<uint32_t>(clips, length)};
  std::vector<float> batch = inputs;
  const bool fitting = fit && fit->iterations > 0;
  constexpr size_t F = landmarks::kBodyLandmarks * landmarks::kLandmarkFeatures;
  if ((mirror_average || fitting) && (model.video_config().kind != "landmarks" || inputs.size() != size_t(W) * F))
    VMP_FAIL(std::string(mirror_average ? "the mirror average" : "fitting to the image points") +
             " is for the landmark lifter's input (" + std::to_string(F) + " floats a frame)");
  if (mirror_average) {
    // The second clip is the window seen in a mirror: its motion, mirrored back, is a second estimate
    // of the same motion, whose errors are not the first one's (BlazePose and the lifter are not
    // symmetric); their mean is 4-5 mm closer on the held-out renders (docs/BLAZEPOSE.md).
    batch.resize(2 * inputs.size());
    for (uint32_t t = 0; t < W; ++t) landmarks::mirror_landmark_features(&inputs[t * F], &batch[(W + t) * F]);
  }
  VideoCode code = model.encode_video(batch, clip);
  if (fitting) fit_image_points(model, batch, clip, code.z.mu, code.orient, code.cam, *fit);
  std::vector<float> motion = model.decode(code.z.mu, clip);
  // Each window's motion is at the prior's canonical heading, which turns with the person; seen from
  // the (still) camera the windows agree, so they are blended there.
  to_camera(motion, code.orient, clip);
  std::vector<float> rows(size_t(length) * kWidth);
  // Where the two passes disagree on which way the person faces (clip rotations over 90 degrees apart,
  // one of BlazePose's front-back confusions), their mean would be neither: the window's own pass alone.
  const uint32_t used = mirror_average && mirror_agrees(code.orient.data(), code.orient.data() + 6) ? 2 : 1;
  for (uint32_t c = 0; c < used; ++c) {
    float* m = &motion[size_t(c) * W * kMotionFeatures];
    float R[9];
    rot::rot6d_to_matrix(&code.orient[size_t(c) * 6], R);
    geo::Vec u(R[1], R[4], R[7]);  // the prior's up (+y) in the camera frame
    std::vector<float> cam(code.cam.begin() + long(size_t(c) * W * 3), code.cam.begin() + long(size_t(c) * W * 3 + length * 3));
    if (c == 1) {  // back through the mirror: the camera frame's x flips
      mirror_features(m, length);
      u.x = -u.x;
      for (uint32_t t = 0; t < length; ++t) cam[t * 3 + 1] = -cam[t * 3 + 1];
    }
    const float share = 1.f / float(used);
    up += u * double(length) * double(share);
    for (uint32_t t = 0; t < length; ++t) {
      float* row = &rows[size_t(t) * kWidth];
      for (uint32_t k = 0; k < kMotionFeatures; ++k) row[k] += share * m[size_t(t) * kMotionFeatures + k];
      for (uint32_t k = 0; k < 3; ++k) row[kMotionFeatures + k] += share * cam[t * 3 + k];
    }
  }
  return rows;
}

void finish_frames(Model& model, const std::vector<float>& rows, uint32_t T, const float* betas, const geo::Mat& camera_from_world,
                   const std::vector<CropWindow>& crops, std::vector<float>& features, std::vector<float>& cam,
                   std::vector<float>& joints, std::vector<float>& joints_2d) {
  features.resize(size_t(T) * kMotionFeatures);
  cam.resize(size_t(T) * 3);
  for (uint32_t t = 0; t < T; ++t) {
    std::copy_n(&rows[size_t(t) * kWidth], kMotionFeatures, &features[size_t(t) * kMotionFeatures]);
    std::copy_n(&rows[size_t(t) * kWidth + kMotionFeatures], 3, &cam[size_t(t) * 3]);
    std::copy_n(betas, kMotionFeatures - 147, &features[size_t(t) * kMotionFeatures + 147]);
  }
  float world_from_camera[9];
  geo::to_rows(glm::transpose(camera_from_world), world_from_camera);
  rotate_features(features.data(), T, world_from_camera);
  std::vector<float> vertices;
  model.pose(features, T, joints, vertices);
  joints_2d.resize(size_t(T) * 48);
  // The root turns about the rest pelvis, not the origin: the joints the camera-frame motion would
  // pose without translation are camera_from_world (J - trans - pelvis) + pelvis.
  const std::vector<float> b(betas, betas + (kMotionFeatures - 147));
  const geo::Vec pelvis = geo::vec3(rest_joints_of(*model.body(), b).data());
  for (uint32_t t = 0; t < T; ++t) {
    const float* row = &features[size_t(t) * kMotionFeatures];
    float X[72];  // the joints without root translation, in the camera frame
    for (int j = 0; j < 24; ++j) {
      const geo::Vec x = camera_from_world * (geo::vec3(&joints[size_t(t) * 72 + 3 * j]) - geo::vec3(row) - pelvis) + pelvis;
      for (int k = 0; k < 3; ++k) X[3 * j + k] = float(x[k]);
    }
    project_joints(X, &cam[size_t(t) * 3], crops[t], &joints_2d[size_t(t) * 48]);
  }
}

}  // namespace vmp::capture_detail
