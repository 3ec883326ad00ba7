// SPDX-License-Identifier: MIT
#include "vmp/landmarks/pose_tracker.h"

#include <algorithm>
#include <cmath>

#include "engine/error.h"
#include "kernels/crop.h"
#include "vmp/landmarks/landmark_features.h"

namespace vmp::landmarks {

namespace {

constexpr float kPi = 3.14159265358979f;
float sigmoid(float x) { return 1.f / (1.f + std::exp(-x)); }
float normalize_radians(float a) { return a - 2 * kPi * std::floor((a + kPi) / (2 * kPi)); }

}  // namespace

std::array<float, 6> region_affine(const PoseRegion& r, uint32_t crop_size) {
  const float c = std::cos(r.rotation), s = std::sin(r.rotation), step = r.size / float(crop_size);
  // As MediaPipe's CPU path (OpenCV's warp from the region's corners to the crop's): crop pixel
  // (u, v) samples centre + R * ((u / S - 1/2) size, (v / S - 1/2) size), R turning by the rotation.
  // (Sampling at pixel centres, (u + 1/2) / S, moved the pose_squats figures by < 0.3 px either way.)
  return {c * step, -s * step, r.cx - 0.5f * r.size * c + 0.5f * r.size * s,
          s * step, c * step,  r.cy - 0.5f * r.size * s - 0.5f * r.size * c};
}

std::array<float, 6> mirrored_crop_affine(const std::array<float, 6>& m, uint32_t crop_size) {
  const float last = float(crop_size - 1);
  return {-m[0], m[1], m[2] + last * m[0], -m[3], m[4], m[5] + last * m[3]};
}

void average_with_mirrored(CropPose& a, const CropPose& mirrored, uint32_t crop_size) {
  const float flip = float(crop_size - 1) / float(crop_size);
  for (uint32_t j = 0; j < kLandmarks; ++j) {
    const Landmark& q = mirrored.points[mirror_landmark(j)];
    Landmark& p = a.points[j];
    p.x = 0.5f * (p.x + (flip - q.x)), p.y = 0.5f * (p.y + q.y), p.z = 0.5f * (p.z + q.z);
    p.visibility = 0.5f * (p.visibility + q.visibility), p.presence = 0.5f * (p.presence + q.presence);
  }
  for (uint32_t j = 0; j < kBodyLandmarks; ++j) {
    const float* q = &mirrored.world[mirror_landmark(j) * 3];
    float* w = &a.world[j * 3];
    w[0] = 0.5f * (w[0] - q[0]), w[1] = 0.5f * (w[1] + q[1]), w[2] = 0.5f * (w[2] + q[2]);
  }
}

PoseRegion region_from_points(float x0, float y0, float x1, float y1) {
  PoseRegion r;
  r.cx = x0, r.cy = y0;
  r.size = 2.f * std::hypot(x1 - x0, y1 - y0) * 1.25f;
  r.rotation = normalize_radians(kPi / 2 - std::atan2(-(y1 - y0), x1 - x0));
  return r;
}

void refine_with_heatmap(std::array<Landmark, kLandmarks>& lm, const std::vector<float>& heatmap, uint32_t kernel,
                         float min_confidence) {
  const int side = 64, layers = int(kLandmarks), half = int(kernel - 1) / 2;
  if (heatmap.size() != size_t(side) * side * kLandmarks) VMP_FAIL("heatmap refinement: the heatmap must be [64, 64, 39]");
  for (int j = 0; j < layers; ++j) {
    const int col = int(lm[size_t(j)].x * side), row = int(lm[size_t(j)].y * side);
    if (lm[size_t(j)].x < 0 || lm[size_t(j)].y < 0 || col >= side || row >= side) continue;
    double sum = 0, wx = 0, wy = 0, peak = 0;
    for (int y = std::max(0, row - half); y < std::min(side, row + half + 1); ++y)
      for (int x = std::max(0, col - half); x < std::min(side, col + half + 1); ++x) {
        const double p = sigmoid(heatmap[size_t((y * side + x) * layers + j)]);
        sum += p, wx += x * p, wy += y * p, peak = std::max(peak, p);
      }
    // MediaPipe's weighted centre is in cell indices over the side (no half-cell shift).
    if (peak >= min_confidence && sum > 0) {
      lm[size_t(j)].x = float(wx / side / sum);
      lm[size_t(j)].y = float(wy / side / sum);
    }
  }
}

void PoseTracker::smooth(FramePose& p, double seconds) {
  if (landmark_filters_.empty()) {
    landmark_filters_.assign(kBodyLandmarks * 3, OneEuroFilter({0.05, 80, 1, 30}));
    aux_filters_.assign(2 * 3, OneEuroFilter({0.01, 10, 1, 30}));
    world_filters_.assign(kBodyLandmarks * 3, OneEuroFilter({0.1, 40, 1, 30}));
  }
  // Speeds over the body's size: the side of the square the unfiltered alignment points span.
  const Landmark &a = p.landmarks[33], &b = p.landmarks[34];
  const double scale = 2.0 * std::hypot(b.x - a.x, b.y - a.y);
  if (scale < 1e-6) return;  // MediaPipe passes such frames through
  auto filter = [&](std::vector<OneEuroFilter>& f, size_t first, size_t count) {
    for (size_t j = 0; j < count; ++j) {
      Landmark& l = p.landmarks[first + j];
      l.x = float(f[j * 3].apply(seconds, 1 / scale, l.x));
      l.y = float(f[j * 3 + 1].apply(seconds, 1 / scale, l.y));
      l.z = float(f[j * 3 + 2].apply(seconds, 1 / scale, l.z));
    }
  };
  filter(landmark_filters_, 0, kBodyLandmarks);
  filter(aux_filters_, 33, 2);
  for (size_t i = 0; i < world_filters_.size(); ++i) p.world[i] = float(world_filters_[i].apply(seconds, 1, p.world[i]));
}

PoseTracker::PoseTracker(engine::Device& device, PoseTrackerOptions options) : device_(device), options_(std::move(options)) {}

PoseTracker::~PoseTracker() = default;

FramePose PoseTracker::process(const uint8_t* bgr, uint32_t width, uint32_t height, double seconds) {
  if (!width || !height) VMP_FAIL("pose tracker: the frame has no pixels");
  if (!landmarks_ || width != width_ || height != height_) {
    if (landmarks_) VMP_FAIL("pose tracker: every frame must have the first one's size (" + std::to_string(width_) + "x" +
                             std::to_string(height_) + ")");
    width_ = width, height_ = height;
    detector_ = std::make_unique<PersonDetector>(device_, options_.detector_weights, width, height);
    LandmarkModelOptions lo;
    lo.heatmap = options_.refine_with_heatmap;
    lo.batch = options_.average_mirrored_crop ? 2 : 1;
    lo.crop = {width, height, 1, true, 1.f, 0.f};
    landmarks_ = std::make_unique<LandmarkModel>(device_, options_.landmark_weights, lo);
  }
  FramePose out;
  PoseRegion region = next_;
  if (!tracking_) {
    const std::vector<Detection> found = detector_->detect_in_frame(bgr, options_.min_detection_score);
    if (found.empty()) return out;
    const Detection& d = found.front();
    region = region_from_points(d.keypoints[0] * width, d.keypoints[1] * height, d.keypoints[2] * width,
                                d.keypoints[3] * height);
    out.from_detector = true;
    landmark_filters_.clear(), aux_filters_.clear(), world_filters_.clear();  // a new track
  }
  std::vector<kernels::CropAffine> crops(1);
  crops[0].m = region_affine(region, kCropSize);
  if (options_.average_mirrored_crop) crops.push_back({mirrored_crop_affine(crops[0].m, kCropSize), 0});
  const std::vector<LandmarkOutput> rs = landmarks_->run_on_frames(bgr, kernels::pack_affines(crops));
  const float flag = rs.size() > 1 ? 0.5f * (rs[0].pose_flag + rs[1].pose_flag) : rs[0].pose_flag;
  out.pose_flag = flag;
  out.region = region;
  if (flag < options_.min_pose_flag) {
    tracking_ = false;
    return out;
  }
  // Landmarks normalised to the crop and refined (each crop's with its own heatmaps), the mirrored
  // crop's averaged in, then turned and scaled into the frame.
  auto in_crop = [&](const LandmarkOutput& r) {
    CropPose p;
    for (uint32_t j = 0; j < kLandmarks; ++j) {
      const float* v = &r.landmarks[j * 5];
      p.points[j] = {v[0] / kCropSize, v[1] / kCropSize, v[2] / kCropSize, sigmoid(v[3]), sigmoid(v[4])};
    }
    if (options_.refine_with_heatmap) refine_with_heatmap(p.points, r.heatmap);
    std::copy(r.world.begin(), r.world.begin() + kBodyLandmarks * 3, p.world.begin());
    return p;
  };
  CropPose pose = in_crop(rs[0]);
  if (rs.size() > 1) average_with_mirrored(pose, in_crop(rs[1]), kCropSize);
  const std::array<Landmark, kLandmarks>& n = pose.points;
  const float c = std::cos(region.rotation), s = std::sin(region.rotation);
  for (uint32_t j = 0; j < kLandmarks; ++j) {
    const float x = n[j].x - 0.5f, y = n[j].y - 0.5f;
    out.landmarks[j] = {region.cx + (c * x - s * y) * region.size, region.cy + (s * x + c * y) * region.size,
                        n[j].z * region.size, n[j].visibility, n[j].presence};
  }
  for (uint32_t j = 0; j < kBodyLandmarks; ++j) {
    const float x = pose.world[j * 3], y = pose.world[j * 3 + 1];
    out.world[j * 3] = c * x - s * y;
    out.world[j * 3 + 1] = s * x + c * y;
    out.world[j * 3 + 2] = pose.world[j * 3 + 2];
  }
  out.found = true;
  if (options_.smooth) smooth(out, seconds);
  const Landmark &p0 = out.landmarks[33], &p1 = out.landmarks[34];
  next_ = region_from_points(p0.x, p0.y, p1.x, p1.y);
  tracking_ = true;
  return out;
}

}  // namespace vmp::landmarks
