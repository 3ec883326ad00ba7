// SPDX-License-Identifier: MIT
// What every graph-op adapter (the engine::OpKernel classes beside each launcher) uses to check a
// node: its tensors, their count and shapes, the activation epilogue its attributes ask for, and the
// factory the registry keeps. Internal to kernels/; not installed for users.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "engine/error.h"
#include "engine/op.h"
#include "kernels/gemm.h"

namespace kernels::adapter {

using engine::BoundTensor;
using engine::Graph;
using engine::Node;
using engine::TensorDesc;

inline const TensorDesc& in_desc(const Graph& g, const Node& n, size_t i) { return g.desc(n.inputs.at(i)); }
inline const TensorDesc& out_desc(const Graph& g, const Node& n, size_t i) { return g.desc(n.outputs.at(i)); }

inline void expect_arity(const Node& n, size_t min_in, size_t max_in, size_t outs) {
  if (n.inputs.size() < min_in || n.inputs.size() > max_in || n.outputs.size() != outs)
    VMP_FAIL("takes " + std::to_string(min_in) + (max_in != min_in ? ".." + std::to_string(max_in) : "") +
             " inputs and " + std::to_string(outs) + " output(s)");
}

// Fails naming the output and the shape it must have.
inline void expect_output_shape(const TensorDesc& y, const std::vector<uint32_t>& want) {
  if (y.shape == want) return;
  std::string text = "[";
  for (size_t i = 0; i < want.size(); ++i) text += (i ? ", " : "") + std::to_string(want[i]);
  VMP_FAIL("output '" + y.name + "' must be " + text + "]");
}

inline void expect_same(const TensorDesc& a, const TensorDesc& b) {
  if (a.shape != b.shape) VMP_FAIL("'" + a.name + "' and '" + b.name + "' must have the same shape");
}

// attrs act (none | gelu | relu | leaky | relu6 | sigmoid), slope, gain.
inline Epilogue epilogue_of(const Node& n) {
  Epilogue e;
  const std::string act = n.attrs.string("act", "none");
  if (act == "gelu") e.act = Activation::gelu;
  else if (act == "relu") e.act = Activation::relu;
  else if (act == "leaky") e.act = Activation::leaky_gain;
  else if (act == "relu6") e.act = Activation::relu6;
  else if (act == "sigmoid") e.act = Activation::sigmoid;
  else if (act != "none") VMP_FAIL("unknown activation '" + act + "'");
  e.slope = static_cast<float>(n.attrs.number("slope", 0.2));
  e.gain = static_cast<float>(n.attrs.number("gain", 1.0));
  return e;
}

// Elementwise ops see a tensor as its padded storage: padding columns are computed too and ignored.
inline uint32_t storage_floats(const TensorDesc& d) { return static_cast<uint32_t>(d.bytes() / 4); }

template <class Op>
engine::OpFactory factory() {
  return [](engine::Device& d, const Graph& g, const Node& n) -> std::unique_ptr<engine::OpKernel> {
    return std::make_unique<Op>(d, g, n);
  };
}

}  // namespace kernels::adapter
