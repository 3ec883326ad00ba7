// SPDX-License-Identifier: MIT
// BlazePose on video, as MediaPipe's pose solution runs it (mediapipe/modules/pose_landmark,
// facts from its graph configs): the person detector gives the first region and a lost track's;
// later frames take the region from the previous frame's landmarks 33 and 34 (the hips' centre and
// a point that sets the body's scale and rotation): a square of 2.5 times their distance, centred
// on 33, turned so that 33 -> 34 points up. The landmark model runs on that rotated crop (cut on the
// device, border replicated); its landmarks are refined with the heatmaps (a 7x7 window's
// confidence-weighted centre, where its peak is >= 0.5), mapped back to frame pixels, and the world
// points turned by the region's rotation. A pose flag below 0.5 drops the track. Smoothing, as
// MediaPipe's default (smooth_landmarks): one-euro filters on the landmarks in pixels (min cutoff
// 0.05, beta 80, speeds over the body's size: twice the 33-34 distance), on the two alignment points
// the next region comes from (0.01, 10) and on the world points (0.1, 40, unscaled); a new track
// restarts them. Not MediaPipe's, and off unless asked for (average_mirrored_crop): the landmark
// model also runs on the crop mirrored left to right, and the two are averaged, the mirrored one
// mapped back (its x flipped, left and right swapped). Its errors on the two pictures are partly
// independent: on held-out renders its world points 119.5 -> 112.7 mm PA-MPJPE (docs/BLAZEPOSE.md).
// Not implemented: visibility smoothing (a low-pass of 0.1 on the visibility
// numbers, which nothing downstream reads as more than a weight) and segmentation (nothing uses it).
#pragma once
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "engine/device.h"
#include "vmp/landmarks/landmark_model.h"
#include "vmp/landmarks/one_euro.h"
#include "vmp/landmarks/person_detector.h"

namespace vmp::landmarks {

// A square region of a frame: centre and side in pixels, rotation in radians (MediaPipe's sense:
// the crop's x axis is the frame's turned by it).
struct PoseRegion {
  float cx = 0, cy = 0, size = 0, rotation = 0;
};
// The crop's affine map (output pixel -> frame pixel) for a region and a crop side.
std::array<float, 6> region_affine(const PoseRegion& r, uint32_t crop_size);
// The affine of the same crop mirrored left to right: crop pixel u samples where u' = S - 1 - u did.
std::array<float, 6> mirrored_crop_affine(const std::array<float, 6>& m, uint32_t crop_size);
// The region two alignment points give (centre point, scale-and-rotation point) in pixels, with
// MediaPipe's 1.25 enlargement.
PoseRegion region_from_points(float x0, float y0, float x1, float y1);

struct Landmark {
  float x = 0, y = 0, z = 0;  // frame pixels (z on the x scale, negative towards the camera)
  float visibility = 0, presence = 0;  // probabilities
};

struct FramePose {
  bool found = false;
  bool from_detector = false;  // the region came from the detector (a new track)
  float pose_flag = 0;
  PoseRegion region;           // where the landmark model looked
  std::array<Landmark, kLandmarks> landmarks{};   // 33 body points, then MediaPipe's 6 auxiliary ones
  std::array<float, kBodyLandmarks * 3> world{};  // metres, hip-centred, turned to the frame
};

// The landmark model's points as fractions of its crop (x, y, z over the crop side) and its world
// points (metres, the crop's axes).
struct CropPose {
  std::array<Landmark, kLandmarks> points{};
  std::array<float, kBodyLandmarks * 3> world{};
};
// `a` becomes the mean of itself and `mirrored`, the landmark model's pose on the same crop mirrored
// left to right (mirrored_crop_affine), mapped back: each point j from mirrored's mirror_landmark(j),
// x -> (S - 1) / S - x in the crop, world x -> -x.
void average_with_mirrored(CropPose& a, const CropPose& mirrored, uint32_t crop_size);

struct PoseTrackerOptions {
  std::string landmark_weights;  // a converted pose_landmark_{lite,full,heavy}
  std::string detector_weights;  // the converted pose_detection
  bool refine_with_heatmap = true;
  bool smooth = true;  // MediaPipe's one-euro filters (off: every frame on its own, as for stills)
  float min_pose_flag = 0.5f, min_detection_score = 0.5f;
  bool average_mirrored_crop = false;  // also run on the mirrored crop and average (above); twice the landmark model's work
};

class PoseTracker {
 public:
  PoseTracker(engine::Device& device, PoseTrackerOptions options);
  ~PoseTracker();
  // One BGR frame (width x height x 3 bytes) at `seconds` (increasing); every frame of a video must
  // have the same size.
  FramePose process(const uint8_t* bgr, uint32_t width, uint32_t height, double seconds);
  void reset() { tracking_ = false; }
  // The landmark model, once the first frame has built it (null before).
  const LandmarkModel* landmark_model() const { return landmarks_.get(); }

 private:
  engine::Device& device_;
  PoseTrackerOptions options_;
  uint32_t width_ = 0, height_ = 0;
  std::unique_ptr<PersonDetector> detector_;
  std::unique_ptr<LandmarkModel> landmarks_;
  bool tracking_ = false;
  PoseRegion next_;
  void smooth(FramePose& p, double seconds);
  std::vector<OneEuroFilter> landmark_filters_, aux_filters_, world_filters_;  // x, y, z each
};

// MediaPipe's heatmap refinement of landmarks normalised to the crop ([0, 1]): for each landmark the
// sigmoid of its heatmap layer over a kernel x kernel window around it; where the window's peak is
// >= min_confidence, the point moves to the window's confidence-weighted centre.
void refine_with_heatmap(std::array<Landmark, kLandmarks>& normalised, const std::vector<float>& heatmap,
                         uint32_t kernel = 7, float min_confidence = 0.5f);

}  // namespace vmp::landmarks
