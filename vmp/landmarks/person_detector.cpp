// SPDX-License-Identifier: MIT
#include "vmp/landmarks/person_detector.h"

#include <algorithm>
#include <cmath>

#include "engine/error.h"
#include "kernels/ops.h"
#include "vmp/io/box_file.h"

namespace vmp::landmarks {

std::vector<Anchor> pose_detector_anchors() {
  // Layers that share a stride share a grid; each layer puts two anchors on every cell (aspect
  // ratio 1 and the interpolated scale), and with fixed_anchor_size only the centres matter.
  const uint32_t strides[5] = {8, 16, 32, 32, 32};
  std::vector<Anchor> anchors;
  for (size_t layer = 0; layer < 5;) {
    size_t last = layer;
    while (last + 1 < 5 && strides[last + 1] == strides[layer]) ++last;
    const uint32_t per_cell = 2 * uint32_t(last - layer + 1);
    const uint32_t cells = (kDetectorSize + strides[layer] - 1) / strides[layer];
    for (uint32_t y = 0; y < cells; ++y)
      for (uint32_t x = 0; x < cells; ++x)
        for (uint32_t k = 0; k < per_cell; ++k) anchors.push_back({(x + 0.5f) / cells, (y + 0.5f) / cells});
    layer = last + 1;
  }
  return anchors;
}

std::vector<Detection> decode_detections(const std::vector<float>& boxes, const std::vector<float>& logits,
                                         const std::vector<Anchor>& anchors, float min_score) {
  if (boxes.size() != anchors.size() * 12 || logits.size() != anchors.size())
    VMP_FAIL("person detector: " + std::to_string(boxes.size()) + " box values and " + std::to_string(logits.size()) +
             " scores for " + std::to_string(anchors.size()) + " anchors");
  const float scale = float(kDetectorSize);
  std::vector<Detection> out;
  for (size_t i = 0; i < anchors.size(); ++i) {
    const float logit = std::clamp(logits[i], -100.f, 100.f);
    const float score = 1.f / (1.f + std::exp(-logit));
    if (score < min_score) continue;
    const float* r = &boxes[i * 12];
    const float cx = r[0] / scale + anchors[i].x, cy = r[1] / scale + anchors[i].y;
    const float w = r[2] / scale, h = r[3] / scale;
    Detection d;
    d.score = score;
    d.xmin = cx - w / 2, d.ymin = cy - h / 2, d.width = w, d.height = h;
    for (uint32_t k = 0; k < kDetectorKeypoints; ++k) {
      d.keypoints[2 * k] = r[4 + 2 * k] / scale + anchors[i].x;
      d.keypoints[2 * k + 1] = r[5 + 2 * k] / scale + anchors[i].y;
    }
    out.push_back(d);
  }
  return out;
}

namespace {

float iou(const Detection& a, const Detection& b) {
  return vmp::iou(Box{a.xmin, a.ymin, a.width, a.height}, Box{b.xmin, b.ymin, b.width, b.height});
}

}  // namespace

std::vector<Detection> weighted_nms(std::vector<Detection> remaining, float threshold) {
  std::stable_sort(remaining.begin(), remaining.end(), [](const Detection& a, const Detection& b) { return a.score > b.score; });
  std::vector<Detection> kept;
  while (!remaining.empty()) {
    const Detection top = remaining.front();
    std::vector<Detection> rest;
    Detection merged = top;
    double total = 0, box[4] = {0, 0, 0, 0};
    std::array<double, 2 * kDetectorKeypoints> kp{};
    for (const Detection& d : remaining) {
      if (&d != &remaining.front() && iou(top, d) <= threshold) {
        rest.push_back(d);
        continue;
      }
      total += d.score;
      box[0] += double(d.xmin) * d.score, box[1] += double(d.ymin) * d.score;
      box[2] += double(d.xmin + d.width) * d.score, box[3] += double(d.ymin + d.height) * d.score;
      for (size_t k = 0; k < kp.size(); ++k) kp[k] += double(d.keypoints[k]) * d.score;
    }
    merged.xmin = float(box[0] / total), merged.ymin = float(box[1] / total);
    merged.width = float(box[2] / total) - merged.xmin, merged.height = float(box[3] / total) - merged.ymin;
    for (size_t k = 0; k < kp.size(); ++k) merged.keypoints[k] = float(kp[k] / total);
    kept.push_back(merged);
    remaining = std::move(rest);
  }
  return kept;
}

Letterbox letterbox_for(uint32_t width, uint32_t height) {
  if (!width || !height) VMP_FAIL("letterbox: the image has no pixels");
  const float aspect = float(width) / float(height);
  Letterbox l;
  if (aspect > 1) l.pad_y = (1.f - 1.f / aspect) / 2;
  else l.pad_x = (1.f - aspect) / 2;
  return l;
}

Detection remove_letterbox(const Detection& d, const Letterbox& l) {
  Detection o = d;
  const float sx = 1.f - 2 * l.pad_x, sy = 1.f - 2 * l.pad_y;
  o.xmin = (d.xmin - l.pad_x) / sx, o.ymin = (d.ymin - l.pad_y) / sy;
  o.width = d.width / sx, o.height = d.height / sy;
  for (uint32_t k = 0; k < kDetectorKeypoints; ++k) {
    o.keypoints[2 * k] = (d.keypoints[2 * k] - l.pad_x) / sx;
    o.keypoints[2 * k + 1] = (d.keypoints[2 * k + 1] - l.pad_y) / sy;
  }
  return o;
}

PersonDetector::PersonDetector(engine::Device& device, const std::string& path, uint32_t width, uint32_t height)
    : file_(path), anchors_(pose_detector_anchors()), width_(width), height_(height) {
  const ConvertedGraph c = converted_graph_of(file_);
  if (c.inputs.size() != 1 || c.inputs[0].shape != std::vector<uint32_t>{1, kDetectorSize, kDetectorSize, 3})
    VMP_FAIL(path + ": the input must be [1, 224, 224, 3] (BlazePose's person detector)");
  for (const GraphTensor& t : c.outputs) {
    if (t.shape == std::vector<uint32_t>{1, kAnchors, 12}) boxes_ = t.name;
    if (t.shape == std::vector<uint32_t>{1, kAnchors, 1}) scores_ = t.name;
  }
  if (boxes_.empty() || scores_.empty())
    VMP_FAIL(path + ": no outputs shaped [1, 2254, 12] and [1, 2254, 1]; is this BlazePose's person detector?");
  FrameCrop crop;
  if (width) crop = {width, height, 1, false, 2.f, -1.f};  // zeros around the frame, [-1, 1]
  graph_ = build_tflite_graph(c, file_, 1, {boxes_, scores_}, crop);
  executor_ = std::make_unique<engine::Executor>(device, graph_.graph, kernels::all_ops(), engine::safetensors_weights(file_));
}

PersonDetector::~PersonDetector() = default;

void PersonDetector::run(const std::vector<float>& input, std::vector<float>* boxes, std::vector<float>* logits) {
  if (width_) VMP_FAIL("person detector: built to crop frames; call detect_in_frame");
  if (input.size() != size_t(kDetectorSize) * kDetectorSize * 3)
    VMP_FAIL("person detector: the input must be 224 x 224 x 3 floats");
  executor_->set_input(graph_.input, input);
  executor_->run();
  *boxes = executor_->output(graph_.outputs.at(boxes_));
  *logits = executor_->output(graph_.outputs.at(scores_));
}

std::vector<Detection> PersonDetector::detect(const std::vector<float>& input, const Letterbox& letterbox, float min_score) {
  std::vector<float> boxes, logits;
  run(input, &boxes, &logits);
  return detections(boxes, logits, letterbox, min_score);
}

std::vector<Detection> PersonDetector::detections(const std::vector<float>& boxes, const std::vector<float>& logits,
                                                  const Letterbox& letterbox, float min_score) const {
  std::vector<Detection> found = weighted_nms(decode_detections(boxes, logits, anchors_, min_score));
  for (Detection& d : found) d = remove_letterbox(d, letterbox);
  return found;
}

std::vector<Detection> PersonDetector::detect_in_frame(const uint8_t* bgr, float min_score) {
  if (!width_) VMP_FAIL("person detector: not built for frames (give their size)");
  // The whole frame in the square of its longer side, centred (MediaPipe's keep_aspect_ratio).
  // As MediaPipe's CPU path (OpenCV's warp from the square's corners): input pixel 0 samples the
  // square's corner point.
  const float side = float(std::max(width_, height_)), step = side / float(kDetectorSize);
  const float x0 = width_ / 2.f - side / 2.f, y0 = height_ / 2.f - side / 2.f;
  const std::vector<float> affine = {step, 0.f, x0, 0.f, step, y0, 0.f, 0.f};
  executor_->set_input_bytes(graph_.frames, bgr, size_t(width_) * height_ * 3);
  executor_->set_input(graph_.affines, affine);
  executor_->run();
  return detections(executor_->output(graph_.outputs.at(boxes_)), executor_->output(graph_.outputs.at(scores_)),
                    letterbox_for(width_, height_), min_score);
}

}  // namespace vmp::landmarks
