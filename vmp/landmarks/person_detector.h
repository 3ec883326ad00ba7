// SPDX-License-Identifier: MIT
// BlazePose's person detector (pose_detection.tflite, shipped in @mediapipe/pose as
// pose_solution_packed_assets.data) on the engine, and the host steps MediaPipe's pose graph runs
// after it: SSD anchors (5 layers, strides 8, 16, 32, 32, 32 on a 224x224 input, fixed size, two per
// cell per layer: 2254), decoding (box and 4 keypoints relative to the anchor, in 224-pixel units;
// the score a sigmoid of the logit clipped to +-100, kept at >= 0.5), weighted non-maximum
// suppression (IoU > 0.3 merged, weighted by score), and the letterbox undone. The keypoints are
// the hips' midpoint, a point that sets the body's scale and rotation, and two for the face.
#pragma once
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "engine/device.h"
#include "engine/executor.h"
#include "engine/safetensors.h"
#include "vmp/landmarks/tflite_graph.h"

namespace vmp::landmarks {

constexpr uint32_t kDetectorSize = 224, kAnchors = 2254, kDetectorKeypoints = 4;

struct Anchor {
  float x = 0, y = 0;  // centre, in [0, 1] of the detector's input
};
// MediaPipe's SsdAnchorsCalculator with pose_detection's options.
std::vector<Anchor> pose_detector_anchors();

struct Detection {
  float score = 0;
  float xmin = 0, ymin = 0, width = 0, height = 0;  // normalised to the image (after the letterbox)
  std::array<float, 2 * kDetectorKeypoints> keypoints{};  // x, y normalised
};

// Decodes the raw outputs (boxes [2254 * 12], logits [2254]) into scored detections above
// min_score, in the detector input's normalised coordinates, before suppression.
std::vector<Detection> decode_detections(const std::vector<float>& boxes, const std::vector<float>& logits,
                                         const std::vector<Anchor>& anchors, float min_score = 0.5f);
// Weighted non-maximum suppression: highest score first, every remaining detection overlapping it
// by IoU > threshold is merged into it (box and keypoints averaged by score) and removed.
std::vector<Detection> weighted_nms(std::vector<Detection> detections, float iou_threshold = 0.3f);

// Where an image lands when letterboxed into a square of the detector's size (keep aspect, zeros
// around it): the padding on each side as fractions of the square.
struct Letterbox {
  float pad_x = 0, pad_y = 0;
};
Letterbox letterbox_for(uint32_t width, uint32_t height);
Detection remove_letterbox(const Detection& d, const Letterbox& l);

class PersonDetector {
 public:
  // width, height: the frames detect_in_frame takes (0: only run and detect, on ready inputs).
  PersonDetector(engine::Device& device, const std::string& weights_path, uint32_t width = 0, uint32_t height = 0);
  ~PersonDetector();
  // input: 224 x 224 x 3 floats in [-1, 1] (the letterboxed image). Raw outputs.
  void run(const std::vector<float>& input, std::vector<float>* boxes, std::vector<float>* logits);
  // The whole step: raw outputs decoded, suppressed, the letterbox removed; best first.
  std::vector<Detection> detect(const std::vector<float>& input, const Letterbox& letterbox, float min_score = 0.5f);
  // A whole BGR frame (the size given at construction), letterboxed on the device; coordinates
  // normalised to the frame.
  std::vector<Detection> detect_in_frame(const uint8_t* bgr, float min_score = 0.5f);
  const std::map<std::string, std::string>& metadata() const { return file_.metadata(); }

 private:
  // Raw outputs -> decoded, suppressed detections with the letterbox removed, best first.
  std::vector<Detection> detections(const std::vector<float>& boxes, const std::vector<float>& logits,
                                    const Letterbox& letterbox, float min_score) const;
  engine::SafetensorsFile file_;
  TfliteGraph graph_;
  std::string boxes_, scores_;
  std::vector<Anchor> anchors_;
  uint32_t width_ = 0, height_ = 0;
  std::unique_ptr<engine::Executor> executor_;
};

}  // namespace vmp::landmarks
