// SPDX-License-Identifier: MIT
// BlazePose GHUM's landmark model (lite, full or heavy, converted from @mediapipe/pose's .tflite by
// `vmp convert-tflite`) on the engine: a batch of 256x256 RGB crops in [0, 1] in, per crop 39
// landmarks (x, y, z in crop pixels, visibility and presence as logits; 33 body points, then 34 and
// 35 that MediaPipe uses for the next frame's region, and four more), the pose flag (a probability),
// and 39 world points in metres centred on the hips. The heatmap and segmentation heads are computed
// only when asked for.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/device.h"
#include "engine/executor.h"
#include "engine/safetensors.h"
#include "vmp/landmarks/tflite_graph.h"

namespace vmp::landmarks {

constexpr uint32_t kLandmarks = 39, kBodyLandmarks = 33, kCropSize = 256;

struct LandmarkOutput {
  std::vector<float> landmarks;  // [39 * 5]: x, y, z, visibility, presence
  float pose_flag = 0;
  std::vector<float> world;      // [39 * 3]
  std::vector<float> heatmap;    // [64, 64, 39] logits, when asked for
};

struct LandmarkModelOptions {
  uint32_t batch = 1;
  bool heatmap = false;  // also compute the heatmap head (MediaPipe refines the landmarks with it)
  FrameCrop crop;        // crop the inputs from frames on the device (run_on_frames)
};

class LandmarkModel {
 public:
  LandmarkModel(engine::Device& device, const std::string& weights_path, const LandmarkModelOptions& options);
  LandmarkModel(engine::Device& device, const std::string& weights_path, uint32_t batch = 1)
      : LandmarkModel(device, weights_path, LandmarkModelOptions{batch, false, {}}) {}
  ~LandmarkModel();
  uint32_t batch() const { return batch_; }
  // images: batch x 256 x 256 x 3 floats (RGB, [0, 1]), row-major. Returns one output per image.
  std::vector<LandmarkOutput> run(const std::vector<float>& images);
  // With options.crop: one BGR frame (width x height x 3 bytes); affines the packed maps of
  // kernels::pack_affines, one per batch item (each crop may look at another region of it).
  std::vector<LandmarkOutput> run_on_frames(const uint8_t* bgr, const std::vector<float>& affines);
  const engine::Executor& executor() const { return *executor_; }
  const TfliteGraph& graph() const { return graph_; }
  const std::map<std::string, std::string>& metadata() const { return file_.metadata(); }

 private:
  std::vector<LandmarkOutput> outputs() const;
  engine::SafetensorsFile file_;
  uint32_t batch_;
  LandmarkModelOptions options_;
  TfliteGraph graph_;
  std::string landmarks_, flag_, world_, heatmap_;  // the model's output names, found by their shapes
  std::unique_ptr<engine::Executor> executor_;
};

}  // namespace vmp::landmarks
