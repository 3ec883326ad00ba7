// SPDX-License-Identifier: MIT
#include "vmp/landmarks/landmark_model.h"

#include "engine/error.h"
#include "kernels/ops.h"

namespace vmp::landmarks {

namespace {

// The landmark model's outputs are told apart by their shapes (their names differ between exports).
std::string output_with_shape(const ConvertedGraph& g, const std::vector<uint32_t>& shape, const std::string& what,
                              const std::string& path) {
  for (const GraphTensor& t : g.outputs)
    if (t.shape == shape) return t.name;
  VMP_FAIL(path + ": no output shaped like BlazePose's " + what + "; is this a BlazePose landmark model?");
}

}  // namespace

LandmarkModel::LandmarkModel(engine::Device& device, const std::string& path, const LandmarkModelOptions& options)
    : file_(path), batch_(options.batch), options_(options) {
  const ConvertedGraph c = converted_graph_of(file_);
  if (c.inputs.size() != 1 || c.inputs[0].shape != std::vector<uint32_t>{1, kCropSize, kCropSize, 3})
    VMP_FAIL(path + ": the input must be [1, 256, 256, 3] (a BlazePose landmark model)");
  landmarks_ = output_with_shape(c, {1, kLandmarks * 5}, "landmarks [1, 195]", path);
  flag_ = output_with_shape(c, {1, 1}, "pose flag [1, 1]", path);
  world_ = output_with_shape(c, {1, kLandmarks * 3}, "world landmarks [1, 117]", path);
  std::vector<std::string> wanted = {landmarks_, flag_, world_};
  if (options.heatmap) {
    heatmap_ = output_with_shape(c, {1, 64, 64, kLandmarks}, "heatmaps [1, 64, 64, 39]", path);
    wanted.push_back(heatmap_);
  }
  graph_ = build_tflite_graph(c, file_, batch_, wanted, options.crop);
  executor_ = std::make_unique<engine::Executor>(device, graph_.graph, kernels::all_ops(), engine::safetensors_weights(file_));
}

LandmarkModel::~LandmarkModel() = default;

std::vector<LandmarkOutput> LandmarkModel::run(const std::vector<float>& images) {
  const size_t per = size_t(kCropSize) * kCropSize * 3;
  if (images.size() != per * batch_)
    VMP_FAIL("landmark model: " + std::to_string(images.size()) + " floats for a batch of " + std::to_string(batch_) +
             " 256x256x3 crops");
  if (options_.crop.width) VMP_FAIL("landmark model: built to crop frames; call run_on_frames");
  executor_->set_input(graph_.input, images);
  executor_->run();
  return outputs();
}

std::vector<LandmarkOutput> LandmarkModel::run_on_frames(const uint8_t* bgr, const std::vector<float>& affines) {
  const FrameCrop& c = options_.crop;
  if (!c.width) VMP_FAIL("landmark model: not built to crop frames (LandmarkModelOptions::crop)");
  if (affines.size() != size_t(batch_) * 8) VMP_FAIL("landmark model: one affine map (8 floats) per batch item");
  if (c.frames != 1) VMP_FAIL("landmark model: one frame per run");
  executor_->set_input_bytes(graph_.frames, bgr, size_t(c.width) * c.height * 3);
  executor_->set_input(graph_.affines, affines);
  executor_->run();
  return outputs();
}

std::vector<LandmarkOutput> LandmarkModel::outputs() const {
  const std::vector<float> lm = executor_->output(graph_.outputs.at(landmarks_));
  const std::vector<float> flag = executor_->output(graph_.outputs.at(flag_));
  const std::vector<float> world = executor_->output(graph_.outputs.at(world_));
  std::vector<LandmarkOutput> out(batch_);
  for (uint32_t b = 0; b < batch_; ++b) {
    out[b].landmarks.assign(lm.begin() + b * kLandmarks * 5, lm.begin() + (b + 1) * kLandmarks * 5);
    out[b].pose_flag = flag[b];
    out[b].world.assign(world.begin() + b * kLandmarks * 3, world.begin() + (b + 1) * kLandmarks * 3);
  }
  if (!heatmap_.empty()) {
    const std::vector<float> hm = executor_->output(graph_.outputs.at(heatmap_));
    const size_t per = size_t(64) * 64 * kLandmarks;
    for (uint32_t b = 0; b < batch_; ++b) out[b].heatmap.assign(hm.begin() + long(b * per), hm.begin() + long((b + 1) * per));
  }
  return out;
}

}  // namespace vmp::landmarks
