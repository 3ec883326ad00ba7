// SPDX-License-Identifier: MIT
// The TFLite reader (vmp/io/tflite.h) and converter (vmp/landmarks/tflite_convert.h) on small models
// written in code (tests/tflite_writer.h): what they read and make of a PAD + fp16 convolution, a
// block-sparse constant densified, and bad files: every prefix of a valid file, a wrong identifier or
// version, indices out of range, an unsupported op; each a clear engine::Error, never a crash.
#include <gtest/gtest.h>

#include <cstring>

#include "engine/error.h"
#include "vmp/io/tflite.h"
#include "vmp/landmarks/tflite_convert.h"
#include "tests/tflite_writer.h"

namespace {

using vmp_test::TfliteModelSpec;
namespace tfl = vmp::tflite;

std::vector<uint8_t> halves_of(const std::vector<uint16_t>& h) {
  std::vector<uint8_t> b(h.size() * 2);
  std::memcpy(b.data(), h.data(), b.size());
  return b;
}
template <class T>
std::vector<uint8_t> bytes_of(const std::vector<T>& v) {
  std::vector<uint8_t> b(v.size() * sizeof(T));
  std::memcpy(b.data(), v.data(), b.size());
  return b;
}

// input [1, 4, 4, 3] -> PAD 1 -> CONV_2D 3x3 stride 2 VALID, RELU6 (fp16 filter through DEQUANTIZE,
// float32 bias) -> [1, 2, 2, 2] -> RESHAPE [1, 8].
TfliteModelSpec tiny_conv_model() {
  TfliteModelSpec m;
  std::vector<uint16_t> filter(2 * 3 * 3 * 3);
  for (size_t i = 0; i < filter.size(); ++i) filter[i] = uint16_t(0x3c00 + i);  // 1.0, 1.0009765625, ...
  m.buffers = {{}, bytes_of(std::vector<int32_t>{0, 0, 1, 1, 1, 1, 0, 0}), halves_of(filter),
               bytes_of(std::vector<float>{0.5f, -0.25f}), bytes_of(std::vector<int32_t>{1, 8})};
  m.tensors = {{{1, 4, 4, 3}, 0, 0, "input_1", {}, {}, {}},   // 0
               {{4, 2}, 2, 1, "paddings", {}, {}, {}},       // 1
               {{1, 6, 6, 3}, 0, 0, "padded", {}, {}, {}},   // 2
               {{2, 3, 3, 3}, 1, 2, "filter_fp16", {}, {}, {}},
               {{2, 3, 3, 3}, 0, 0, "filter", {}, {}, {}},   // 4
               {{2}, 0, 3, "bias", {}, {}, {}},              // 5
               {{1, 2, 2, 2}, 0, 0, "conv", {}, {}, {}},     // 6
               {{2}, 2, 4, "new_shape", {}, {}, {}},         // 7
               {{1, 8}, 0, 0, "Identity", {}, {}, {}}};      // 8
  m.inputs = {0};
  m.outputs = {8};
  vmp_test::TfliteOpSpec pad{tfl::PAD, {0, 1}, {2}, 0, {}, {}};
  vmp_test::TfliteOpSpec deq{tfl::DEQUANTIZE, {3}, {4}, 0, {}, {}};
  // Conv2DOptions: padding 0 (byte), stride_w 1, stride_h 2, fused_activation_function 3 (byte).
  vmp_test::TfliteOpSpec conv{tfl::CONV_2D, {2, 4, 5}, {6}, 1, {{1, 2}, {2, 2}}, {{0, tfl::valid}, {3, tfl::act_relu6}}};
  vmp_test::TfliteOpSpec reshape{tfl::RESHAPE, {6, 7}, {8}, 0, {}, {}};
  m.ops = {pad, deq, conv, reshape};
  return m;
}

TEST(TfliteReader, ReadsTensorsOperatorsOptionsAndBuffers) {
  const tfl::Model m = tfl::parse_model(vmp_test::write_tflite(tiny_conv_model()), "tiny.tflite");
  EXPECT_EQ(m.version, 3u);
  EXPECT_EQ(m.description, "vmp test model");
  ASSERT_EQ(m.tensors.size(), 9u);
  EXPECT_EQ(m.tensors[3].name, "filter_fp16");
  EXPECT_EQ(m.tensors[3].type, tfl::float16);
  EXPECT_EQ(m.tensors[2].shape, (std::vector<int32_t>{1, 6, 6, 3}));
  ASSERT_EQ(m.operators.size(), 4u);
  EXPECT_EQ(m.operators[2].builtin, tfl::CONV_2D);
  EXPECT_EQ(m.operators[2].options.padding, tfl::valid);
  EXPECT_EQ(m.operators[2].options.stride_h, 2);
  EXPECT_EQ(m.operators[2].options.activation, tfl::act_relu6);
  EXPECT_EQ(m.operators[2].options.dilation_w, 1) << "an absent field takes the schema's default";
  EXPECT_EQ(m.int32_values(1), (std::vector<int32_t>{0, 0, 1, 1, 1, 1, 0, 0}));
  const std::vector<float> filter = m.float_values(3);
  ASSERT_EQ(filter.size(), 54u);
  EXPECT_EQ(filter[0], 1.0f);
  EXPECT_EQ(filter[1], 1.0009765625f);
  EXPECT_EQ(m.float_values(5), (std::vector<float>{0.5f, -0.25f}));
  EXPECT_EQ(m.inputs, std::vector<int32_t>{0});
  EXPECT_EQ(m.outputs, std::vector<int32_t>{8});
}

TEST(TfliteConverter, FoldsThePadKeepsFp16BitsAndReordersTheFilter) {
  const tfl::Model m = tfl::parse_model(vmp_test::write_tflite(tiny_conv_model()), "tiny.tflite");
  const vmp::landmarks::ConvertedGraph g = vmp::landmarks::convert_tflite(m);
  ASSERT_EQ(g.nodes.size(), 2u) << "PAD folded into the convolution, DEQUANTIZE made a weight";
  const vmp::landmarks::GraphNode& conv = g.nodes[0];
  EXPECT_EQ(conv.op, "conv2d");
  EXPECT_EQ(conv.inputs[0], "input_1");
  EXPECT_EQ(conv.numbers.at("pad"), 1);
  EXPECT_EQ(conv.numbers.at("pad_end"), 1);
  EXPECT_EQ(conv.numbers.at("stride"), 2);
  EXPECT_EQ(conv.strings.at("act"), "relu6");
  EXPECT_EQ(g.nodes[1].op, "reshape");
  EXPECT_EQ(g.nodes[1].output, "Identity");
  ASSERT_EQ(g.weights.size(), 2u);
  const engine::TensorToWrite& w = g.weights[0];
  EXPECT_EQ(w.shape, (std::vector<uint64_t>{2, 3, 3, 3}));
  ASSERT_EQ(w.halves.size(), 54u) << "fp16 stays fp16";
  // TFLite [Cout, KH, KW, Cin] -> [Cout, Cin, KH, KW]: out (co, ci, ky, kx) = in (co, ky, kx, ci).
  for (uint16_t co = 0; co < 2; ++co)
    for (uint16_t ci = 0; ci < 3; ++ci)
      for (uint16_t ky = 0; ky < 3; ++ky)
        for (uint16_t kx = 0; kx < 3; ++kx)
          EXPECT_EQ(w.halves[((co * 3 + ci) * 3 + ky) * 3 + kx], uint16_t(0x3c00 + ((co * 3 + ky) * 3 + kx) * 3 + ci));
  EXPECT_EQ(g.weights[1].values, (std::vector<float>{0.5f, -0.25f}));
  // The graph survives its JSON.
  const vmp::landmarks::ConvertedGraph back = vmp::landmarks::parse_graph_json(vmp::landmarks::graph_json(g), "json");
  ASSERT_EQ(back.nodes.size(), 2u);
  EXPECT_EQ(back.nodes[0].numbers, conv.numbers);
  EXPECT_EQ(back.outputs[0].shape, (std::vector<uint32_t>{1, 8}));
}

TEST(TfliteConverter, SamePaddingAtStrideTwoPadsAfterOnly) {
  EXPECT_EQ(vmp::landmarks::tflite_same_padding(256, 3, 2).before, 0u);
  EXPECT_EQ(vmp::landmarks::tflite_same_padding(256, 3, 2).after, 1u);
  EXPECT_EQ(vmp::landmarks::tflite_same_padding(7, 3, 2).before, 1u);
  EXPECT_EQ(vmp::landmarks::tflite_same_padding(7, 3, 2).after, 1u);
  EXPECT_EQ(vmp::landmarks::tflite_same_padding(64, 5, 1).before, 2u);
  EXPECT_EQ(vmp::landmarks::tflite_same_padding(16, 5, 2).before, 1u);
  EXPECT_EQ(vmp::landmarks::tflite_same_padding(16, 5, 2).after, 2u);
  EXPECT_EQ(vmp::landmarks::tflite_same_padding(2, 2, 1).after, 1u);
}

TEST(TfliteReader, DensifiesABlockSparseConstant) {
  // A [4, 4] matrix of 2x2 blocks: block row 0 holds block column 1, block row 1 block column 0.
  tfl::Sparsity s;
  s.traversal_order = {0, 1, 2, 3};
  s.block_map = {0, 1};
  s.dims.resize(4);
  s.dims[0].dense_size = 2;
  s.dims[1].sparse = true, s.dims[1].segments = {0, 1, 2}, s.dims[1].indices = {1, 0};
  s.dims[2].dense_size = 2;
  s.dims[3].dense_size = 2;
  const std::vector<float> dense = tfl::densify(s, {4, 4}, {1, 2, 3, 4, 5, 6, 7, 8}, "sparse");
  const std::vector<float> want = {0, 0, 1, 2, 0, 0, 3, 4, 5, 6, 0, 0, 7, 8, 0, 0};
  EXPECT_EQ(dense, want);
  // The same through a file: a sparse fp32 constant.
  TfliteModelSpec m;
  m.buffers = {{}, bytes_of(std::vector<float>{1, 2, 3, 4, 5, 6, 7, 8})};
  vmp_test::TfliteTensorSpec t{{4, 4}, 0, 1, "sparse", {0, 1, 2, 3}, {0, 1}, {}};
  t.dims = {{false, 2, {}, {}}, {true, 0, {0, 1, 2}, {1, 0}}, {false, 2, {}, {}}, {false, 2, {}, {}}};
  m.tensors = {t, {{4, 4}, 0, 0, "dense", {}, {}, {}}};
  m.ops = {{tfl::DENSIFY, {0}, {1}, 0, {}, {}}};
  m.inputs = {0};
  m.outputs = {1};
  const tfl::Model parsed = tfl::parse_model(vmp_test::write_tflite(m), "sparse.tflite");
  EXPECT_EQ(parsed.float_values(0), want);
  // Bad layouts are errors: indices past the dim, too few values.
  s.dims[1].indices = {2, 0};
  EXPECT_THROW(tfl::densify(s, {4, 4}, {1, 2, 3, 4, 5, 6, 7, 8}, "sparse"), engine::Error);
  s.dims[1].indices = {1, 0};
  EXPECT_THROW(tfl::densify(s, {4, 4}, {1, 2, 3}, "sparse"), engine::Error);
}

std::string error_of(const std::vector<uint8_t>& bytes) {
  try {
    const tfl::Model m = tfl::parse_model(bytes, "bad.tflite");
    vmp::landmarks::convert_tflite(m);
  } catch (const engine::Error& e) {
    return e.what();
  }
  return "";
}

TEST(TfliteReader, EveryPrefixOfAValidFileIsAClearError) {
  const std::vector<uint8_t> good = vmp_test::write_tflite(tiny_conv_model());
  EXPECT_EQ(error_of(good), "");
  for (size_t n = 0; n < good.size(); ++n) {
    const std::string e = error_of(std::vector<uint8_t>(good.begin(), good.begin() + long(n)));
    EXPECT_NE(e, "") << "a " << n << "-byte prefix was accepted";
    EXPECT_NE(e.find("bad.tflite"), std::string::npos) << e;
  }
}

TEST(TfliteReader, BadFilesNameTheProblem) {
  auto expect_error = [](const std::vector<uint8_t>& bytes, const std::string& part) {
    const std::string e = error_of(bytes);
    EXPECT_NE(e.find(part), std::string::npos) << "wanted '" << part << "' in: " << e;
  };
  std::vector<uint8_t> b = vmp_test::write_tflite(tiny_conv_model());
  b[5] = 'X';
  expect_error(b, "TFL3");
  TfliteModelSpec m = tiny_conv_model();
  m.version = 2;
  expect_error(vmp_test::write_tflite(m), "schema version 2");
  m = tiny_conv_model();
  m.ops[2].inputs[0] = 42;
  expect_error(vmp_test::write_tflite(m), "tensor index 42 of 9");
  m = tiny_conv_model();
  m.tensors[5].buffer = 17;
  expect_error(vmp_test::write_tflite(m), "buffer 17 of 5");
  m = tiny_conv_model();
  m.buffers[3].pop_back();  // the bias holds 7 bytes, not 8
  expect_error(vmp_test::write_tflite(m), "'bias' holds 7 bytes");
  m = tiny_conv_model();
  m.ops[3].builtin = 25;  // SOFTMAX
  expect_error(vmp_test::write_tflite(m), "operator 3 (op 25): this op is not supported");
  m = tiny_conv_model();
  m.tensors[6].shape = {1, 3, 3, 2};  // not what VALID stride 2 gives
  expect_error(vmp_test::write_tflite(m), "the output's height");
  m = tiny_conv_model();
  m.ops[2].byte_fields[1].second = tfl::act_tanh;
  expect_error(vmp_test::write_tflite(m), "fused activation 4 is not supported");
  EXPECT_THROW(tfl::read_model("/nonexistent/model.tflite"), engine::Error);
}

}  // namespace
