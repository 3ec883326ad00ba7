// SPDX-License-Identifier: MIT
#include "vmp/landmarks/tflite_convert.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "engine/error.h"
#include "vmp/io/sha256.h"

namespace vmp::landmarks {

namespace {

using tflite::Model;
using tflite::Operator;

// A constant as the converter carries it: fp16 bits when the file stored fp16 (kept bit for bit),
// else float32.
struct Constant {
  std::vector<int32_t> shape;
  bool half = false;
  std::vector<uint16_t> halves;
  std::vector<float> floats;
  size_t size() const { return half ? halves.size() : floats.size(); }
};

Constant read_constant(const Model& m, int32_t index) {
  const tflite::Tensor& t = m.tensor(index);
  Constant c;
  c.shape = t.shape;
  if (t.type == tflite::float16 && !t.has_sparsity) {
    uint64_t size = 0;
    const uint8_t* p = m.data(t, &size);
    c.half = true;
    c.halves.resize(size / 2);
    for (size_t i = 0; i < c.halves.size(); ++i) c.halves[i] = uint16_t(p[2 * i] | (p[2 * i + 1] << 8));
  } else {
    c.floats = m.float_values(index);
  }
  return c;
}

// out[o] = in[src(o)] for a permutation of a rank-4 constant: `perm[d]` is the input axis that
// becomes output axis d.
Constant permuted(const Constant& in, const int perm[4]) {
  if (in.shape.size() != 4) VMP_FAIL("a rank-4 constant was expected");
  Constant out;
  out.half = in.half;
  int32_t s[4], stride_in[4];
  for (int d = 0; d < 4; ++d) s[d] = in.shape[size_t(perm[d])];
  stride_in[3] = 1;
  for (int d = 2; d >= 0; --d) stride_in[d] = stride_in[d + 1] * in.shape[size_t(d + 1)];
  out.shape = {s[0], s[1], s[2], s[3]};
  const size_t n = in.size();
  out.halves.resize(in.half ? n : 0);
  out.floats.resize(in.half ? 0 : n);
  size_t o = 0;
  for (int32_t a = 0; a < s[0]; ++a)
    for (int32_t b = 0; b < s[1]; ++b)
      for (int32_t c = 0; c < s[2]; ++c)
        for (int32_t d = 0; d < s[3]; ++d, ++o) {
          const int32_t idx[4] = {a, b, c, d};
          size_t src = 0;
          for (int k = 0; k < 4; ++k) src += size_t(idx[k]) * size_t(stride_in[perm[k]]);
          if (in.half) out.halves[o] = in.halves[src];
          else out.floats[o] = in.floats[src];
        }
  return out;
}

std::vector<uint32_t> dims(const std::vector<int32_t>& shape, const std::string& what) {
  std::vector<uint32_t> d;
  for (int32_t x : shape) {
    if (x <= 0) VMP_FAIL(what + ": a dimension of " + std::to_string(x));
    d.push_back(uint32_t(x));
  }
  return d;
}

std::string activation_name(int32_t act, const std::string& what) {
  switch (act) {
    case tflite::act_none: return "none";
    case tflite::act_relu: return "relu";
    case tflite::act_relu6: return "relu6";
    default: VMP_FAIL(what + ": fused activation " + std::to_string(act) + " is not supported (none, RELU, RELU6)");
  }
}

// The fp16 bits of f when f is exactly an fp16 value (checked by widening back), else false.
bool exact_half(float f, uint16_t* h) {
  if (!std::isfinite(f)) return false;
  uint32_t bits;
  std::memcpy(&bits, &f, 4);
  const uint16_t sign = uint16_t((bits >> 16) & 0x8000u);
  const float a = std::fabs(f);
  if (a == 0.f) {
    *h = sign;
  } else if (a >= 6.103515625e-05f) {  // normal halves: the low 13 mantissa bits must be zero
    const int e = int((bits >> 23) & 0xffu) - 127;
    if (e > 15) return false;
    *h = uint16_t(sign | uint16_t((e + 15) << 10) | uint16_t((bits & 0x7fffffu) >> 13));
  } else {  // subnormal halves: multiples of 2^-24
    const float q = std::ldexp(a, 24);
    if (q != std::floor(q) || q >= 1024.f) return false;
    *h = uint16_t(sign | uint16_t(q));
  }
  return engine::half_to_float(*h) == f;
}

// Float constants that hold only fp16 values (the detector's sparse weights are stored as float32
// but were fp16) are kept as fp16: the same numbers in half the bytes.
void narrow_to_half_when_exact(Constant& c) {
  if (c.half || c.floats.empty()) return;
  std::vector<uint16_t> h(c.floats.size());
  for (size_t i = 0; i < h.size(); ++i)
    if (!exact_half(c.floats[i], &h[i])) return;
  c.half = true;
  c.halves = std::move(h);
  c.floats.clear();
}

}  // namespace

PadPair tflite_same_padding(uint32_t in, uint32_t kernel, uint32_t stride) {
  if (!stride) VMP_FAIL("SAME padding: stride must be positive");
  const uint32_t out = (in + stride - 1) / stride;
  const int64_t total = std::max<int64_t>(int64_t(out - 1) * stride + kernel - int64_t(in), 0);
  return {static_cast<uint32_t>(total / 2), static_cast<uint32_t>(total - total / 2)};
}

ConvertedGraph convert_tflite(const Model& m) {
  ConvertedGraph g;
  const size_t nt = m.tensors.size();
  std::vector<int> consumers(nt, 0);
  for (const Operator& op : m.operators)
    for (int32_t i : op.inputs)
      if (i >= 0) consumers[size_t(i)]++;
  std::vector<bool> is_io(nt, false);
  for (int32_t i : m.inputs) is_io[size_t(i)] = true;
  for (int32_t i : m.outputs) is_io[size_t(i)] = true;
  // The model's inputs and outputs keep their names (callers ask for them); they must be printable
  // ASCII, as they go into JSON. Every other tensor is named by its index.
  for (size_t i = 0; i < nt; ++i)
    if (is_io[i]) {
      const std::string& name = m.tensors[i].name;
      bool printable = !name.empty();
      for (char ch : name) printable = printable && ch >= 0x20 && ch < 0x7f;
      if (!printable) VMP_FAIL(m.label + ": the name of model input or output tensor " + std::to_string(i) + " is empty or not printable ASCII");
    }
  auto name_of = [&](int32_t i) { return is_io[size_t(i)] ? m.tensor(i).name : "t" + std::to_string(i); };

  // Constants: stored ones, and what DEQUANTIZE and DENSIFY make of them.
  std::map<int32_t, Constant> constants;
  auto constant = [&](int32_t i, const std::string& what) -> const Constant& {
    auto it = constants.find(i);
    if (it != constants.end()) return it->second;
    if (i < 0 || !m.is_constant(m.tensor(i))) VMP_FAIL(what + ": input '" + m.tensor(i).name + "' is not a constant");
    return constants.emplace(i, read_constant(m, i)).first->second;
  };
  // A PAD of the image only (batch and channels unpadded, the same amount on every side) whose
  // every consumer is a VALID convolution: folded into them. tensor -> {padded source, amount}.
  std::map<int32_t, std::pair<int32_t, uint32_t>> folded_pads;

  for (const Operator& op : m.operators)
    if (op.builtin == tflite::PAD && op.inputs.size() == 2 && op.inputs[0] >= 0 && op.outputs.size() == 1) {
      const std::vector<int32_t> p = m.int32_values(op.inputs[1]);
      const int32_t out = op.outputs[0];
      bool foldable = p.size() == 8 && p[0] == 0 && p[1] == 0 && p[6] == 0 && p[7] == 0 && p[2] == p[3] && p[2] == p[4] &&
                      p[2] == p[5] && p[2] > 0 && !is_io[size_t(out)];
      for (const Operator& c : m.operators)
        for (size_t k = 0; k < c.inputs.size(); ++k)
          if (c.inputs[k] == out)
            foldable = foldable && k == 0 && (c.builtin == tflite::CONV_2D || c.builtin == tflite::DEPTHWISE_CONV_2D) &&
                       c.options.padding == tflite::valid;
      if (foldable) folded_pads[out] = {op.inputs[0], uint32_t(p[2])};
    }

  for (int32_t i : m.inputs) g.inputs.push_back({m.tensor(i).name, dims(m.tensor(i).shape, m.label)});
  for (int32_t i : m.outputs) g.outputs.push_back({m.tensor(i).name, dims(m.tensor(i).shape, m.label)});

  int index = 0;
  for (const Operator& op : m.operators) {
    const std::string kind = tflite::builtin_name(op.builtin);
    const std::string what = m.label + ": operator " + std::to_string(index++) + " (" + kind + ")";
    if (op.outputs.size() != 1) VMP_FAIL(what + ": has " + std::to_string(op.outputs.size()) + " outputs (vmp reads one)");
    const int32_t out = op.outputs[0];
    if (op.builtin == tflite::DEQUANTIZE || op.builtin == tflite::DENSIFY) {
      if (op.inputs.size() != 1) VMP_FAIL(what + ": takes one input");
      Constant c = constant(op.inputs[0], what);  // sparse constants arrive densified
      c.shape = m.tensor(out).shape;
      if (c.size() != m.elements(m.tensor(out)))
        VMP_FAIL(what + ": the output's shape holds " + std::to_string(m.elements(m.tensor(out))) + " values, the constant " +
                 std::to_string(c.size()));
      narrow_to_half_when_exact(c);
      constants[out] = std::move(c);
      continue;
    }
    if (folded_pads.count(out)) continue;  // its consumers take the padding
    GraphNode n;
    n.name = "n" + std::to_string(g.nodes.size());
    n.output = name_of(out);
    n.shape = dims(m.tensor(out).shape, what);
    for (int32_t i : op.inputs)
      if (i < 0 && op.builtin != tflite::CONV_2D && op.builtin != tflite::DEPTHWISE_CONV_2D)
        VMP_FAIL(what + ": an omitted input");
    auto activation_input = [&](size_t k) {
      if (k >= op.inputs.size()) VMP_FAIL(what + ": has " + std::to_string(op.inputs.size()) + " inputs");
      const int32_t i = op.inputs[k];
      if (m.is_constant(m.tensor(i)) || constants.count(i)) VMP_FAIL(what + ": input " + std::to_string(k) + " is a constant");
      auto f = folded_pads.find(i);
      return name_of(f != folded_pads.end() ? f->second.first : i);
    };
    auto add_weight = [&](const std::string& suffix, const Constant& c) {
      engine::TensorToWrite w;
      w.name = n.name + "." + suffix;
      for (int32_t d : c.shape) w.shape.push_back(uint64_t(d));
      if (c.half) w.halves = c.halves;
      else w.values = c.floats;
      n.inputs.push_back(w.name);
      g.weights.push_back(std::move(w));
    };
    const tflite::Options& o = op.options;
    switch (op.builtin) {
      case tflite::CONV_2D:
      case tflite::DEPTHWISE_CONV_2D: {
        const bool depthwise = op.builtin == tflite::DEPTHWISE_CONV_2D;
        if (op.inputs.size() < 2 || op.inputs.size() > 3) VMP_FAIL(what + ": takes x, a filter and a bias");
        if (o.dilation_w != 1 || o.dilation_h != 1) VMP_FAIL(what + ": dilation is not supported");
        if (o.stride_w != o.stride_h || o.stride_w < 1) VMP_FAIL(what + ": strides must be equal and positive");
        const tflite::Tensor& x = m.tensor(op.inputs[0]);
        uint32_t folded = 0;
        if (auto f = folded_pads.find(op.inputs[0]); f != folded_pads.end()) folded = f->second.second;
        const Constant& w = constant(op.inputs[1], what);
        if (w.shape.size() != 4 || x.shape.size() != 4) VMP_FAIL(what + ": x and the filter must be rank 4");
        const uint32_t KH = uint32_t(w.shape[1]), KW = uint32_t(w.shape[2]);
        if (x.shape[1] <= int32_t(2 * folded) || x.shape[2] <= int32_t(2 * folded) || w.shape[1] <= 0 || w.shape[2] <= 0)
          VMP_FAIL(what + ": sizes out of range");
        const uint32_t H = uint32_t(x.shape[1]) - 2 * folded, W = uint32_t(x.shape[2]) - 2 * folded;
        PadPair py{folded, folded}, px{folded, folded};
        if (o.padding == tflite::same) py = tflite_same_padding(H, KH, uint32_t(o.stride_h)), px = tflite_same_padding(W, KW, uint32_t(o.stride_w));
        if (py.before != px.before || py.after != px.after)
          VMP_FAIL(what + ": padding differs between rows and columns (vmp pads both alike)");
        if (H + py.before + py.after < KH || W + px.before + px.after < KW) VMP_FAIL(what + ": the filter is larger than the input");
        const uint32_t Ho = (H + py.before + py.after - KH) / uint32_t(o.stride_h) + 1;
        if (n.shape.size() != 4 || n.shape[1] != Ho)
          VMP_FAIL(what + ": the output's height is not what the padding gives (" + std::to_string(Ho) + ")");
        n.inputs.push_back(activation_input(0));
        if (depthwise) {
          if (w.shape[0] != 1 || o.depth_multiplier != 1 || w.shape[3] != x.shape[3])
            VMP_FAIL(what + ": only depth multiplier 1 is supported");
          Constant dw = w;
          dw.shape = {w.shape[1], w.shape[2], w.shape[3]};
          n.op = "depthwise_conv2d";
          add_weight("weight", dw);
        } else {
          if (w.shape[3] != x.shape[3]) VMP_FAIL(what + ": the filter's input channels differ from x's");
          static const int to_oihw[4] = {0, 3, 1, 2};  // [Cout, KH, KW, Cin] -> [Cout, Cin, KH, KW]
          n.op = "conv2d";
          add_weight("weight", permuted(w, to_oihw));
        }
        if (op.inputs.size() == 3 && op.inputs[2] >= 0) {
          add_weight("bias", constant(op.inputs[2], what));
          n.numbers["bias"] = 1;
        }
        n.numbers["stride"] = o.stride_h;
        n.numbers["pad"] = py.before;
        n.numbers["pad_end"] = py.after;
        n.strings["act"] = activation_name(o.activation, what);
        break;
      }
      case tflite::ADD:
        if (op.inputs.size() != 2) VMP_FAIL(what + ": takes two inputs");
        if (m.tensor(op.inputs[0]).shape != m.tensor(op.inputs[1]).shape || m.tensor(op.inputs[0]).shape != m.tensor(out).shape)
          VMP_FAIL(what + ": broadcasting is not supported (both inputs must have the output's shape)");
        n.op = "scaled_add";
        n.inputs = {activation_input(0), activation_input(1)};
        n.numbers = {{"alpha", 1}, {"beta", 1}};
        n.strings["act"] = activation_name(o.activation, what);
        break;
      case tflite::RESIZE_BILINEAR:
        if (!o.half_pixel_centers || o.align_corners)
          VMP_FAIL(what + ": only half-pixel centres are supported (not align_corners or the legacy mapping)");
        n.op = "upsample_bilinear";
        n.inputs = {activation_input(0)};
        break;
      case tflite::MAX_POOL_2D: {
        if (o.filter_w != o.filter_h || o.stride_w != o.stride_h || o.filter_w < 1 || o.stride_w < 1)
          VMP_FAIL(what + ": the window and strides must be square and positive");
        if (op.inputs.size() != 1) VMP_FAIL(what + ": takes one input");
        const tflite::Tensor& x = m.tensor(op.inputs[0]);
        if (x.shape.size() != 4 || x.shape[1] <= 0) VMP_FAIL(what + ": x must be [N, H, W, C]");
        PadPair p;
        if (o.padding == tflite::same) p = tflite_same_padding(uint32_t(x.shape[1]), uint32_t(o.filter_h), uint32_t(o.stride_h));
        n.op = "maxpool2d";
        n.inputs = {activation_input(0)};
        n.numbers = {{"kernel", o.filter_h}, {"stride", o.stride_h}, {"pad", p.before}, {"pad_end", p.after}};
        if (o.activation != tflite::act_none) VMP_FAIL(what + ": a fused activation on a pool is not supported");
        break;
      }
      case tflite::LOGISTIC:
      case tflite::RELU:
      case tflite::RELU6:
        n.op = "activation";
        n.inputs = {activation_input(0)};
        n.strings["act"] = op.builtin == tflite::LOGISTIC ? "sigmoid" : op.builtin == tflite::RELU ? "relu" : "relu6";
        break;
      case tflite::PAD: {
        if (op.inputs.size() != 2) VMP_FAIL(what + ": takes x and its paddings");
        const std::vector<int32_t> p = m.int32_values(op.inputs[1]);
        if (p.size() != 8 || p[0] != 0 || p[1] != 0) VMP_FAIL(what + ": only rank-4 padding of rows, columns and channels");
        for (int32_t v : p)
          if (v < 0) VMP_FAIL(what + ": negative padding");
        n.op = "pad";
        n.inputs = {activation_input(0)};
        n.numbers = {{"top", p[2]}, {"bottom", p[3]}, {"left", p[4]}, {"right", p[5]}, {"front", p[6]}, {"back", p[7]}};
        break;
      }
      case tflite::RESHAPE:
        n.op = "reshape";
        n.inputs = {activation_input(0)};
        break;
      case tflite::CONCATENATION: {
        for (size_t k = 0; k < op.inputs.size(); ++k) n.inputs.push_back(activation_input(k));
        const int32_t rank = int32_t(n.shape.size());
        const int32_t axis = o.axis < 0 ? o.axis + rank : o.axis;
        if (axis < 0 || axis >= rank) VMP_FAIL(what + ": axis " + std::to_string(o.axis) + " out of range");
        if (o.activation != tflite::act_none) VMP_FAIL(what + ": a fused activation on a concatenation is not supported");
        // The engine's concatenations: along the token axis of [B, L, C] (the detector's boxes), or
        // of two inputs along the last axis when both are multiples of 4.
        if (rank == 3 && axis == 1) {
          n.op = "concat_tokens";
        } else if (axis == rank - 1 && n.inputs.size() == 2 && !m.tensor(op.inputs[0]).shape.empty() &&
                   !m.tensor(op.inputs[1]).shape.empty() && m.tensor(op.inputs[0]).shape.back() % 4 == 0 &&
                   m.tensor(op.inputs[1]).shape.back() % 4 == 0) {
          n.op = "concat_last";
        } else {
          VMP_FAIL(what + ": only [B, L, C] along L, or two inputs along a last axis of multiples of 4");
        }
        break;
      }
      case tflite::DEPTH_TO_SPACE:
        n.op = "depth_to_space";
        n.inputs = {activation_input(0)};
        if (o.block_size < 1) VMP_FAIL(what + ": block size " + std::to_string(o.block_size));
        n.numbers["block"] = o.block_size;
        break;
      default:
        VMP_FAIL(what + ": this op is not supported by vmp's TFLite converter");
    }
    g.nodes.push_back(std::move(n));
  }
  return g;
}

std::string graph_json(const ConvertedGraph& g) {
  nlohmann::json j;
  auto tensors = [](const std::vector<GraphTensor>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (const GraphTensor& t : v) a.push_back({{"name", t.name}, {"shape", t.shape}});
    return a;
  };
  j["inputs"] = tensors(g.inputs);
  j["outputs"] = tensors(g.outputs);
  j["nodes"] = nlohmann::json::array();
  for (const GraphNode& n : g.nodes) {
    nlohmann::json e = {{"op", n.op}, {"name", n.name}, {"inputs", n.inputs}, {"output", n.output}, {"shape", n.shape}};
    if (!n.numbers.empty()) e["numbers"] = n.numbers;
    if (!n.strings.empty()) e["strings"] = n.strings;
    j["nodes"].push_back(std::move(e));
  }
  return j.dump();
}

ConvertedGraph parse_graph_json(const std::string& text, const std::string& what) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) VMP_FAIL(what + ": the graph is not a JSON object");
  auto fail = [&](const std::string& where, const std::string& problem) { VMP_FAIL(what + ": graph " + where + ": " + problem); };
  auto shape_of = [&](const nlohmann::json& s, const std::string& where) {
    if (!s.is_array() || s.empty() || s.size() > 6) fail(where, "shape must be a list of 1 to 6 sizes");
    std::vector<uint32_t> d;
    for (const auto& x : s) {
      if (!x.is_number_unsigned() || x.get<uint64_t>() == 0 || x.get<uint64_t>() > (1u << 24)) fail(where, "a size out of range");
      d.push_back(x.get<uint32_t>());
    }
    return d;
  };
  auto string_of = [&](const nlohmann::json& o, const char* key, const std::string& where) {
    if (!o.is_object() || !o.contains(key) || !o[key].is_string() || o[key].get<std::string>().empty())
      fail(where, std::string("needs a non-empty string '") + key + "'");
    return o[key].get<std::string>();
  };
  ConvertedGraph g;
  for (const char* side : {"inputs", "outputs"}) {
    if (!j.contains(side) || !j[side].is_array() || j[side].empty()) fail(side, "must be a non-empty list");
    for (const auto& t : j[side]) {
      const std::string w = std::string(side) + " entry";
      if (!t.is_object() || !t.contains("shape")) fail(w, "needs a name and a shape");
      (side[0] == 'i' ? g.inputs : g.outputs).push_back({string_of(t, "name", w), shape_of(t["shape"], w)});
    }
  }
  if (!j.contains("nodes") || !j["nodes"].is_array()) fail("nodes", "must be a list");
  size_t i = 0;
  for (const auto& e : j["nodes"]) {
    const std::string w = "node " + std::to_string(i++);
    GraphNode n;
    n.op = string_of(e, "op", w);
    n.name = string_of(e, "name", w);
    n.output = string_of(e, "output", w);
    if (!e.contains("shape")) fail(w, "needs a shape");
    n.shape = shape_of(e["shape"], w);
    if (!e.contains("inputs") || !e["inputs"].is_array() || e["inputs"].empty()) fail(w, "needs a list of inputs");
    for (const auto& x : e["inputs"]) {
      if (!x.is_string() || x.get<std::string>().empty()) fail(w, "inputs must be names");
      n.inputs.push_back(x.get<std::string>());
    }
    if (e.contains("numbers")) {
      if (!e["numbers"].is_object()) fail(w, "numbers must be an object");
      for (const auto& [k, v] : e["numbers"].items()) {
        if (!v.is_number() || !std::isfinite(v.get<double>())) fail(w, "number '" + k + "' is not a finite number");
        n.numbers[k] = v.get<double>();
      }
    }
    if (e.contains("strings")) {
      if (!e["strings"].is_object()) fail(w, "strings must be an object");
      for (const auto& [k, v] : e["strings"].items()) {
        if (!v.is_string()) fail(w, "string '" + k + "' is not a string");
        n.strings[k] = v.get<std::string>();
      }
    }
    g.nodes.push_back(std::move(n));
  }
  return g;
}

void write_converted(const std::string& tflite_path, const std::string& out_path, const Provenance& p) {
  const Model m = tflite::read_model(tflite_path);
  const ConvertedGraph g = convert_tflite(m);
  std::map<std::string, std::string> meta;
  meta["format"] = kGraphFormat;
  meta["graph"] = graph_json(g);
  meta["source"] = p.source_name;
  meta["source_sha256"] = sha256_hex(m.bytes.data(), m.bytes.size());
  meta["package"] = p.package;
  meta["license"] = p.license;
  meta["attribution"] = p.attribution;
  engine::write_safetensors(out_path, g.weights, meta);
}

}  // namespace vmp::landmarks
