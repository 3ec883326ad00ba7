// SPDX-License-Identifier: MIT
#include "vmp/landmarks/tflite_graph.h"

#include <set>

#include "engine/error.h"

namespace vmp::landmarks {

ConvertedGraph converted_graph_of(const engine::SafetensorsFile& f) {
  const auto& meta = f.metadata();
  auto format = meta.find("format");
  if (format == meta.end() || format->second != kGraphFormat)
    VMP_FAIL(f.path() + ": not a converted TFLite model (metadata 'format' is not " + kGraphFormat +
             "); convert the .tflite with `vmp convert-tflite`");
  auto graph = meta.find("graph");
  if (graph == meta.end()) VMP_FAIL(f.path() + ": metadata has no 'graph'");
  return parse_graph_json(graph->second, f.path());
}

TfliteGraph build_tflite_graph(const ConvertedGraph& c, const engine::SafetensorsFile& weights, uint32_t batch,
                               const std::vector<std::string>& wanted_names, const FrameCrop& crop) {
  if (batch == 0) VMP_FAIL("tflite graph: batch must be positive");
  if (c.inputs.size() != 1) VMP_FAIL(weights.path() + ": the model must have one input");
  auto batched = [&](std::vector<uint32_t> s) {
    if (s[0] != 1) VMP_FAIL(weights.path() + ": tensors must have batch 1 in the converted graph");
    s[0] = batch;
    return s;
  };
  // Who produces each tensor, and how many nodes read it.
  std::map<std::string, size_t> producer;
  std::map<std::string, int> readers;
  std::map<std::string, std::vector<uint32_t>> shape_of;
  shape_of[c.inputs[0].name] = c.inputs[0].shape;
  for (size_t i = 0; i < c.nodes.size(); ++i) {
    const GraphNode& n = c.nodes[i];
    if (producer.count(n.output) || n.output == c.inputs[0].name)
      VMP_FAIL(weights.path() + ": tensor '" + n.output + "' is written twice");
    producer[n.output] = i;
    shape_of[n.output] = n.shape;
    for (const std::string& in : n.inputs) readers[in]++;
  }
  std::vector<std::string> wanted = wanted_names;
  if (wanted.empty())
    for (const GraphTensor& t : c.outputs) wanted.push_back(t.name);
  std::set<std::string> model_outputs;
  for (const GraphTensor& t : c.outputs) model_outputs.insert(t.name);
  // The nodes the wanted outputs need, walking back from them.
  std::vector<bool> needed(c.nodes.size(), false);
  std::vector<std::string> stack;
  for (const std::string& w : wanted) {
    if (!model_outputs.count(w)) VMP_FAIL(weights.path() + ": the model has no output '" + w + "'");
    stack.push_back(w);
  }
  while (!stack.empty()) {
    const std::string t = stack.back();
    stack.pop_back();
    auto p = producer.find(t);
    if (p == producer.end() || needed[p->second]) continue;
    needed[p->second] = true;
    for (const std::string& in : c.nodes[p->second].inputs) stack.push_back(in);
  }

  TfliteGraph out;
  engine::Graph& g = out.graph;
  std::map<std::string, engine::TensorId> ids;  // converted tensor name -> engine tensor
  out.input = c.inputs[0].name;
  if (crop.width == 0) {
    ids[out.input] = g.input(out.input, batched(c.inputs[0].shape));
  } else {
    const std::vector<uint32_t> in = batched(c.inputs[0].shape);
    if (in.size() != 4 || in[1] != in[2] || in[3] != 3 || crop.height == 0 || crop.frames == 0)
      VMP_FAIL(weights.path() + ": a frame crop needs a square RGB input [N, S, S, 3] and frames of a size");
    out.frames = "frames";
    out.affines = "affines";
    const engine::TensorId frames = g.input(out.frames, {crop.frames, (crop.width * crop.height * 3 + 3) / 4});
    const engine::TensorId affines = g.input(out.affines, {batch, 8});
    const engine::TensorId image = g.tensor(out.input, in);
    engine::Attributes a;
    a.numbers = {{"width", crop.width}, {"height", crop.height}, {"replicate", crop.replicate ? 1 : 0},
                 {"scale", crop.scale}, {"offset", crop.offset}};
    g.add("crop_image", {frames, affines}, {image}, a, "crop");
    ids[out.input] = image;
  }
  auto weight = [&](const std::string& name) {
    auto it = ids.find(name);
    if (it != ids.end()) return it->second;
    const engine::TensorInfo& info = weights.info(name);
    std::vector<uint32_t> s;
    for (uint64_t d : info.shape) s.push_back(static_cast<uint32_t>(d));
    return ids[name] = g.weight(name, s);
  };
  auto activation = [&](const std::string& name, const GraphNode& n) {
    auto it = ids.find(name);
    if (it == ids.end()) VMP_FAIL(weights.path() + ": node " + n.name + " reads '" + name + "' before it is written");
    return it->second;
  };
  auto is_weight = [&](const GraphNode& n, size_t k) { return k > 0 && weights.has(n.inputs[k]); };

  // Residual fusion: add node -> the conv it absorbs and which operand that conv produces.
  std::map<size_t, std::pair<size_t, size_t>> fused;  // add index -> {conv index, operand}
  std::set<size_t> absorbed;
  std::set<std::string> wanted_set(wanted.begin(), wanted.end());
  for (size_t i = 0; i < c.nodes.size(); ++i) {
    const GraphNode& a = c.nodes[i];
    if (!needed[i] || a.op != "scaled_add" || a.numbers.count("alpha") == 0 || a.numbers.at("alpha") != 1 ||
        a.numbers.at("beta") != 1)
      continue;
    const std::string add_act = a.strings.count("act") ? a.strings.at("act") : "none";
    for (size_t k = 0; k < 2; ++k) {
      auto p = producer.find(a.inputs[k]);
      if (p == producer.end() || readers[a.inputs[k]] != 1 || wanted_set.count(a.inputs[k]) || absorbed.count(p->second))
        continue;
      const GraphNode& conv = c.nodes[p->second];
      const std::string conv_act = conv.strings.count("act") ? conv.strings.at("act") : "none";
      if (conv.op != "conv2d" || (conv_act != "none" && add_act != "none")) continue;
      if (conv.shape != shape_of[a.inputs[1 - k]]) continue;
      fused[i] = {p->second, k};
      absorbed.insert(p->second);
      break;
    }
  }

  auto emit = [&](const GraphNode& n, const std::vector<engine::TensorId>& inputs, engine::Attributes attrs) {
    const engine::TensorId y = g.tensor(n.output, batched(n.shape));
    g.add(n.op, inputs, {y}, std::move(attrs), n.name);
    ids[n.output] = y;
  };
  for (size_t i = 0; i < c.nodes.size(); ++i) {
    const GraphNode& n = c.nodes[i];
    if (!needed[i] || absorbed.count(i)) continue;
    engine::Attributes attrs;
    attrs.numbers = n.numbers;
    attrs.strings = n.strings;
    if (n.op == "reshape") {
      const engine::TensorId src = activation(n.inputs.at(0), n);
      const engine::TensorDesc& from = g.desc(src);
      engine::TensorDesc to;
      to.shape = batched(n.shape);
      if (from.elements() != to.elements())
        VMP_FAIL(weights.path() + ": node " + n.name + ": a reshape must keep the element count");
      // With the last axis kept the padded rows are the same bytes, and consumers that read rows see
      // the same rows; any other reshape moves the data.
      if (from.last() == to.last()) {
        ids[n.output] = src;
        continue;
      }
      emit(n, {src}, {});
      continue;
    }
    auto f = fused.find(i);
    if (f != fused.end()) {
      const GraphNode& conv = c.nodes[f->second.first];
      std::vector<engine::TensorId> in{activation(conv.inputs[0], conv)};
      for (size_t k = 1; k < conv.inputs.size(); ++k) in.push_back(weight(conv.inputs[k]));
      in.push_back(activation(n.inputs[1 - f->second.second], n));
      engine::Attributes ca;
      ca.numbers = conv.numbers;
      ca.strings = conv.strings;
      ca.numbers["residual"] = 1;
      const std::string add_act = n.strings.count("act") ? n.strings.at("act") : "none";
      if (add_act != "none") ca.strings["act"] = add_act, ca.numbers["act_after_residual"] = 1;
      GraphNode merged = conv;
      merged.output = n.output;
      merged.name = conv.name + "+" + n.name;
      emit(merged, in, std::move(ca));
      out.fused_adds++;
      continue;
    }
    std::vector<engine::TensorId> in;
    for (size_t k = 0; k < n.inputs.size(); ++k)
      in.push_back(is_weight(n, k) ? weight(n.inputs[k]) : activation(n.inputs[k], n));
    emit(n, in, std::move(attrs));
  }
  for (const std::string& w : wanted) {
    if (!producer.count(w)) VMP_FAIL(weights.path() + ": no node writes the output '" + w + "'");
    const engine::TensorId t = activation(w, c.nodes[producer.at(w)]);
    g.mark_output(t);
    out.outputs[w] = g.desc(t).name;
    out.output_shapes[w] = g.desc(t).shape;
  }
  return out;
}

}  // namespace vmp::landmarks
