// SPDX-License-Identifier: MIT
// The graph IR: named tensors (shape, role) and nodes (op name, inputs, outputs, attributes), built
// through a small builder API. The engine knows no op by name: kernels/ registers them (op.h).
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace engine {

enum class Role { input, output, weight, intermediate };
const char* role_name(Role r);

// Tensors are float32, row-major; the last axis is stored padded to a multiple of 4 floats so every
// row starts on a 16-byte texel (row_stride()).
struct TensorDesc {
  std::string name;
  std::vector<uint32_t> shape;
  Role role = Role::intermediate;
  uint32_t last() const { return shape.empty() ? 1 : shape.back(); }
  uint32_t row_stride() const { return (last() + 3u) & ~3u; }
  uint64_t rows() const;      // product of all axes but the last
  uint64_t elements() const;  // rows() * last()
  uint64_t bytes() const { return rows() * row_stride() * 4; }
};

struct TensorId {
  uint32_t index = 0;
};

struct Attributes {
  std::map<std::string, double> numbers;
  std::map<std::string, std::string> strings;
  double number(const std::string& key, double fallback) const;
  std::string string(const std::string& key, const std::string& fallback) const;
};

struct Node {
  std::string op;
  std::string name;
  std::vector<TensorId> inputs, outputs;
  Attributes attrs;
};

class Graph {
 public:
  TensorId input(const std::string& name, std::vector<uint32_t> shape);
  TensorId weight(const std::string& name, std::vector<uint32_t> shape);
  TensorId tensor(const std::string& name, std::vector<uint32_t> shape);  // an intermediate
  void mark_output(TensorId t);
  // Adds a node; its outputs must not have been written by another node (single assignment), its
  // inputs must exist. Nodes run in the order they are added, which is therefore a topological order.
  void add(const std::string& op, std::vector<TensorId> inputs, std::vector<TensorId> outputs, Attributes attrs = {},
           const std::string& name = "");

  const TensorDesc& desc(TensorId t) const { return tensors_.at(t.index); }
  const std::vector<TensorDesc>& tensors() const { return tensors_; }
  const std::vector<Node>& nodes() const { return nodes_; }
  TensorId find(const std::string& name) const;  // throws if absent

 private:
  TensorId add_tensor(const std::string& name, std::vector<uint32_t> shape, Role role);
  std::vector<TensorDesc> tensors_;
  std::vector<bool> written_;
  std::map<std::string, uint32_t> by_name_;
  std::vector<Node> nodes_;
};

}  // namespace engine
