// SPDX-License-Identifier: MIT
// The engine graph of a converted TFLite model (vmp/landmarks/tflite_convert.h), at any batch size:
// one builder for BlazePose lite, full and heavy and the person detector. It keeps only the nodes
// the requested outputs need (the landmark model's segmentation and heatmap heads cost as much as
// the rest), makes RESHAPEs that keep the last axis aliases (the same padded rows), and
// fuses a residual ADD into the convolution that produces one of its operands (the conv then
// runs where the ADD stood, with the other operand as its residual and the ADD's activation).
#pragma once
#include <map>
#include <string>
#include <vector>

#include "engine/graph.h"
#include "engine/safetensors.h"
#include "vmp/landmarks/tflite_convert.h"

namespace vmp::landmarks {

// Feed the model from video frames instead of a ready input tensor: the graph takes the frames'
// bytes and one affine map per batch item, and crops them on the device (kernels/crop.h).
struct FrameCrop {
  uint32_t width = 0, height = 0;  // the frames' size; 0: no crop, the graph takes the model's input
  uint32_t frames = 1;             // frames uploaded per run
  bool replicate = true;           // the border: replicated (the landmark model) or zero (the detector)
  float scale = 1.f, offset = 0.f; // byte / 255 * scale + offset
};

struct TfliteGraph {
  engine::Graph graph;
  std::string input;                             // the engine tensor the image goes into (no crop)
  std::string frames, affines;                   // with a FrameCrop: the inputs instead
  std::map<std::string, std::string> outputs;    // model output name -> engine tensor to read
  std::map<std::string, std::vector<uint32_t>> output_shapes;  // at the batch built
  uint32_t fused_adds = 0;                       // ADDs folded into their producing convolution
};

// `wanted`: the model outputs to compute (empty: all of them). Throws naming the node on a graph it
// cannot build.
TfliteGraph build_tflite_graph(const ConvertedGraph& converted, const engine::SafetensorsFile& weights, uint32_t batch,
                               const std::vector<std::string>& wanted = {}, const FrameCrop& crop = {});

// The converted graph kept in a weights file's metadata; throws when the file is not one.
ConvertedGraph converted_graph_of(const engine::SafetensorsFile& weights);

}  // namespace vmp::landmarks
