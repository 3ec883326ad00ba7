// SPDX-License-Identifier: MIT
// How kernels/ plugs ops into the engine: a factory per op name builds an OpKernel for one node,
// checking its shapes and attributes at compile time; the executor then asks it to record.
#pragma once
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "engine/buffer.h"
#include "engine/graph.h"
#include "engine/stream.h"

namespace engine {

class Device;

// How an op wants a weight laid out on the device.
enum class WeightLayout {
  natural,     // as stored: [..., last] with rows padded to 4
  transposed,  // a 2-D weight [out, in] stored as [in, round_up4(out)] (what kernels::Linear streams fastest)
};

// A 2-D weight [out, in] (row-major, as PyTorch stores it) in WeightLayout::transposed:
// [in, round_up4(out)], padding columns zero.
std::vector<float> transposed_layout(const float* weight, uint32_t out, uint32_t in);

struct BoundTensor {
  const TensorDesc* desc = nullptr;
  Binding binding;  // desc->bytes() rounded up by texel_friendly_bytes()
};

class OpKernel {
 public:
  virtual ~OpKernel() = default;
  // Records the node's dispatches. Multi-dispatch ops put barriers between their own stages; the
  // executor orders the node against the others.
  virtual void record(Stream& s, const std::vector<BoundTensor>& inputs,
                      const std::vector<BoundTensor>& outputs) const = 0;
  virtual double flops() const { return 0; }
  virtual double bytes() const { return 0; }
  // Index of an input whose bytes output 0 may overwrite (elementwise ops), or -1.
  virtual int in_place_input() const { return -1; }
  virtual WeightLayout weight_layout(size_t /*input*/) const { return WeightLayout::natural; }
  // Ops that prepare their own weights (pack, fold batch-norm, ...) return true; the executor then
  // calls load_weights once at compile with a fetcher of each weight input's dense host values, and
  // binds nothing for those inputs (their BoundTensor has no buffer).
  virtual bool owns_weights() const { return false; }
  virtual void load_weights(Device& /*device*/, const std::function<std::vector<float>(size_t input)>& /*fetch*/) {}
  // Bytes of device scratch the op needs while it runs (the executor plans it like an intermediate).
  virtual uint64_t scratch_bytes() const { return 0; }
  // Called with the scratch binding before record, when scratch_bytes() > 0.
  virtual void set_scratch(const Binding&) {}
};

using OpFactory = std::function<std::unique_ptr<OpKernel>(Device&, const Graph&, const Node&)>;

// The attribute keys an op reads, by kind. A node with a key its op does not declare, or a declared
// key of the other kind, is an error when the graph is compiled: a misspelled attribute would
// otherwise be a silent default.
struct OpAttributes {
  std::vector<std::string> numbers, strings;
};

class OpRegistry {
 public:
  void add(const std::string& op, OpFactory factory, OpAttributes attributes = {});
  const OpFactory& get(const std::string& op) const;  // throws naming the op
  bool has(const std::string& op) const { return ops_.count(op) != 0; }
  const OpAttributes& attributes(const std::string& op) const;  // throws naming the op
  std::vector<std::string> names() const;
  // Throws naming the key and what the op takes when `n` has an attribute its op does not declare.
  void check_attributes(const Node& n) const;

 private:
  struct Entry {
    OpFactory factory;
    OpAttributes attributes;
  };
  const Entry& entry(const std::string& op) const;
  std::map<std::string, Entry> ops_;
};

}  // namespace engine
