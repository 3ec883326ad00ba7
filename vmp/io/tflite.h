// SPDX-License-Identifier: MIT
// TensorFlow Lite model files (.tflite): a FlatBuffer of TFLite's schema (tensorflow/lite/schema/
// schema.fbs). This reads the part of the schema an inference graph of float convolutions needs:
// the first subgraph's tensors (shape, type, buffer, sparsity), operators (builtin code, inputs,
// outputs and the options of the ops vmp knows), and the constant buffers. No TensorFlow: the reader
// walks the FlatBuffer itself, checks every offset, length and index against the file, and every
// error names the file, the table and the problem. It parses outside input, so it has a fuzz target
// (tests/fuzz/fuzz_tflite.cpp).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace vmp::tflite {

// TensorType values of the schema that vmp reads.
enum TensorType : int32_t { float32 = 0, float16 = 1, int32 = 2, uint8 = 3, int64 = 4, int8 = 9 };
const char* type_name(int32_t type);
size_t type_size(int32_t type);  // 0 for a type vmp does not read

// BuiltinOperator values of the ops vmp reads (others keep their number and are named "op <n>").
enum Builtin : int32_t {
  ADD = 0,
  CONCATENATION = 2,
  CONV_2D = 3,
  DEPTHWISE_CONV_2D = 4,
  DEPTH_TO_SPACE = 5,
  DEQUANTIZE = 6,
  LOGISTIC = 14,
  MAX_POOL_2D = 17,
  RELU = 19,
  RELU6 = 21,
  RESHAPE = 22,
  RESIZE_BILINEAR = 23,
  PAD = 34,
  DENSIFY = 124,
};
std::string builtin_name(int32_t code);

enum Padding : int32_t { same = 0, valid = 1 };
enum Activation : int32_t { act_none = 0, act_relu = 1, act_relu_n1_to_1 = 2, act_relu6 = 3, act_tanh = 4 };

// A sparse constant's layout (SparsityParameters): dims in traversal order, each dense (size) or
// compressed (CSR segments and indices); block_map names the original dims that are blocked.
struct DimensionMetadata {
  bool sparse = false;
  int32_t dense_size = 0;
  std::vector<int32_t> segments, indices;
};
struct Sparsity {
  std::vector<int32_t> traversal_order, block_map;
  std::vector<DimensionMetadata> dims;
};

struct Tensor {
  std::string name;
  std::vector<int32_t> shape;
  int32_t type = float32;
  uint32_t buffer = 0;  // index into Model::buffers; buffer 0 is the schema's empty sentinel
  bool has_sparsity = false;
  Sparsity sparsity;
};

// The options of the ops in Builtin, one struct for all (fields an op has no use for keep defaults).
struct Options {
  int32_t padding = same;
  int32_t stride_w = 1, stride_h = 1, dilation_w = 1, dilation_h = 1;
  int32_t filter_w = 0, filter_h = 0;  // pools
  int32_t depth_multiplier = 1;
  int32_t activation = act_none;
  int32_t axis = 0;        // concatenation
  int32_t block_size = 0;  // depth_to_space
  bool align_corners = false, half_pixel_centers = false;
  std::vector<int32_t> new_shape;  // reshape (optional; the shape input is the other source)
};

struct Operator {
  int32_t builtin = 0;       // BuiltinOperator
  std::string custom_code;   // for CUSTOM ops
  int32_t version = 1;
  std::vector<int32_t> inputs, outputs;  // tensor indices; -1 is an omitted optional input
  int32_t options_type = 0;  // the BuiltinOptions union's type
  Options options;
};

struct Model {
  std::string label;  // the file's path or the label given, for errors
  uint32_t version = 0;
  std::string description;
  std::vector<Tensor> tensors;
  std::vector<Operator> operators;
  std::vector<int32_t> inputs, outputs;
  // Each buffer's bytes as [offset, offset + size) inside `bytes` (size 0: no data).
  struct Span {
    uint64_t offset = 0, size = 0;
  };
  std::vector<Span> buffers;
  std::vector<uint8_t> bytes;  // the whole file

  const Tensor& tensor(int32_t index) const;  // throws naming the model and the index
  // A tensor's constant data (empty when it has none); its size is checked against shape and type
  // unless the tensor is sparse.
  const uint8_t* data(const Tensor& t, uint64_t* size) const;
  bool is_constant(const Tensor& t) const;
  // A constant int32 tensor's values (PAD's paddings, RESHAPE's and RESIZE's sizes).
  std::vector<int32_t> int32_values(int32_t index) const;
  // A constant float tensor's values widened to float32: FLOAT32 as is, FLOAT16 widened, sparse
  // constants densified (TFLite's DENSIFY).
  std::vector<float> float_values(int32_t index) const;
  uint64_t elements(const Tensor& t) const;  // product of the shape (every dim checked positive)
};

Model read_model(const std::string& path);
// An image already in memory; `label` names it in errors.
Model parse_model(std::vector<uint8_t> bytes, const std::string& label);

// Expands a sparse constant to its dense row-major values: `values` are the stored (non-zero
// block) elements in traversal order, `shape` the dense shape.
std::vector<float> densify(const Sparsity& s, const std::vector<int32_t>& shape, const std::vector<float>& values,
                           const std::string& what);

}  // namespace vmp::tflite
