// SPDX-License-Identifier: MIT
// TFLite model -> a graph the engine builds, with its weights: what `vmp convert-tflite` writes and
// vmp/landmarks/tflite_graph.h builds from. The conversion is a faithful op-for-op translation of
// the float inference graph into engine op names, with the TFLite-only steps resolved on the host:
// DEQUANTIZE (fp16 constants) and DENSIFY (sparse constants) become weights, a PAD that only pads
// the image before a VALID convolution becomes that convolution's padding, SAME padding becomes
// explicit before/after amounts, and weights are laid out as the engine's ops read them (conv2d:
// PyTorch's [Cout, Cin, KH, KW]; depthwise_conv2d: [KH, KW, C]). fp16 weights keep their bytes.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "engine/safetensors.h"
#include "vmp/io/tflite.h"

namespace vmp::landmarks {

// One node of the converted graph: an engine op with the names of its input tensors (activations
// first, then its weights) and its one output.
struct GraphNode {
  std::string op, name;
  std::vector<std::string> inputs;
  std::string output;
  std::vector<uint32_t> shape;  // the output's shape at batch 1
  std::map<std::string, double> numbers;
  std::map<std::string, std::string> strings;
};

struct GraphTensor {
  std::string name;
  std::vector<uint32_t> shape;  // at batch 1
};

struct ConvertedGraph {
  std::vector<GraphTensor> inputs, outputs;
  std::vector<GraphNode> nodes;
  std::vector<engine::TensorToWrite> weights;
};

// What the converter records about where the model came from (written into the metadata).
struct Provenance {
  std::string source_name;  // e.g. "pose_landmark_full.tflite"
  std::string package;      // e.g. "@mediapipe/pose@0.5.1675469404"
  std::string license = "Apache-2.0";
  std::string attribution;
};

ConvertedGraph convert_tflite(const tflite::Model& model);

// TFLite's SAME padding for one axis: the output is ceil(in / stride), and the padding that needs is
// split with the smaller half before (so at stride 2 an even input is padded only after).
struct PadPair {
  uint32_t before = 0, after = 0;
};
PadPair tflite_same_padding(uint32_t in, uint32_t kernel, uint32_t stride);

// The graph as the JSON kept in the weights file's metadata ("graph"), and back; the reader checks
// every field and names the node on error.
std::string graph_json(const ConvertedGraph& g);
ConvertedGraph parse_graph_json(const std::string& text, const std::string& what);

// Converts `tflite_path` and writes `out_path` (safetensors: the weights, and metadata "graph",
// "format", "source", "source_sha256", "package", "license", "attribution"), through a temporary file.
void write_converted(const std::string& tflite_path, const std::string& out_path, const Provenance& provenance);

constexpr const char* kGraphFormat = "vmp.tflite_graph/1";

}  // namespace vmp::landmarks
