// SPDX-License-Identifier: MIT
// Motion capture from a video, end to end on a vmp::Model: frames decoded, the person found and
// followed (vmp/capture/person_track.h), cropped, run through the video encoder and the generator in
// overlapping windows, blended, and posed with the body model; then the projected skeleton. With a
// landmark lifter (video encoder kind "landmarks") BlazePose finds and follows the person, and its
// landmarks (vmp/landmarks/landmark_features.h) are the encoder's input instead of the crops.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "vmp/capture/image_point_fit.h"
#include "vmp/capture/person_track.h"
#include "vmp/capture/video_frames.h"
#include "vmp/landmarks/pose_tracker.h"
#include "vmp/math/geometry.h"
#include "vmp/model/model.h"
#include "vmp/motion/clips.h"

namespace vmp {

// stage ("detect", "capture", "overlay"), units done, units in all (0: not known yet).
using Progress = std::function<void(const char* stage, size_t done, size_t total)>;

struct CaptureOptions {
  uint32_t window = 0;   // frames per window; 0: the video encoder's max_frames
  uint32_t overlap = 0;  // frames shared by neighbouring windows; 0: a quarter of the window
  float context = 1.2f;  // crop side / the box's longer side
  int smooth_radius = 2; // boxes averaged over 2 r + 1 frames
  std::string boxes;     // a box file (vmp/capture/person_track.h); empty: the HOG people detector
  bool silhouette = true; // with the detector: the still-camera silhouette's box where there is one
  double folder_fps = 25;
  // A video encoder of kind "landmarks" (the landmark lifter) reads BlazePose's landmarks instead of crops:
  // its tracker's weights (the boxes above are then unused; the person's box is the landmarks').
  landmarks::PoseTrackerOptions blazepose;
  // The landmark lifter also runs on each window's mirror image and the two motions are averaged
  // (capture_detail::capture_window): 4-5 mm closer on held-out renders for twice the lifter's work.
  bool mirror_average = true;
  // The landmark lifter: each pass's latent, clip rotation and camera fitted to BlazePose's image points
  // under the prior (vmp/capture/image_point_fit.h), 4 Gauss-Newton steps by default (0: off).
  ImagePointFitOptions fit;
  Progress progress;
};

struct VideoMotion {
  MotionClip motion;            // at the video's frame rate; trans relative to the first frame
  std::vector<float> features;  // [T, 157] as the generator gives them, blended
  std::vector<float> cam;       // [T, 3]: weak-perspective camera [s, cx, cy] in the crop
  std::vector<float> joints;    // [T, 24, 3]: posed SMPL joints, metres, in the motion's upright world
  std::array<float, 9> camera_rotation{};  // world -> camera (row-major; camera x right, y down, z forward)
  std::vector<float> joints_2d; // [T, 24, 2]: the joints projected into the frame, pixels
  PersonTrack track;
  std::vector<CropWindow> crops;
  int width = 0, height = 0;
  size_t silhouette_boxes = 0;  // frames whose box is the silhouette's (the rest: HOG, a box file, or filled)
  size_t windows = 0;
  std::vector<landmarks::FramePose> poses;  // the landmark model's: BlazePose on every frame
  uint32_t window = 0, overlap = 0;  // the sizes used (CaptureOptions' defaults resolved)
};

// Throws engine::Error naming the input for unreadable, empty or undecodable videos and bad box files.
VideoMotion capture_video(Model& model, const std::string& input, const CaptureOptions& options);
// The same on any frame source (e.g. frames in memory); `given_boxes`, when not empty, replaces the
// detector and options.boxes (one entry per frame, none: no person).
VideoMotion capture_video(Model& model, FrameSource& frames, const CaptureOptions& options,
                          const std::vector<std::optional<Box>>& given_boxes = {});

// The upright world the captured motion is written in, from the prior's up direction seen from the
// camera (the video encoder's clip rotations applied to +y, averaged over the windows): its rows are
// the world's axes in camera coordinates, y = up, x = the camera's right made level, z = x cross y
// (towards the camera). A level camera gives diag(1, -1, -1): world x right, y up, z towards the camera.
geo::Mat upright_world(const geo::Vec& up_in_camera);

// The weak-perspective projection of docs/MODEL.md §6.5: x = s (X + cx), y = s (Y + cy) in crop
// coordinates [-1, 1] (the joints without root translation), then into frame pixels.
void project_joints(const float* joints_no_trans, const float* cam, const CropWindow& crop, float* out_xy);

// The input's frames with the projected skeleton and the person's box drawn over them (frames with no
// detected person say so), written as a video (.mp4 / .avi) atomically.
void write_overlay(const std::string& input, const VideoMotion& r, const std::vector<int32_t>& parents,
                   const std::string& out, const CaptureOptions& options);

}  // namespace vmp
