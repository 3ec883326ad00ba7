// SPDX-License-Identifier: MIT
#include "engine/graph.h"

#include "engine/error.h"

namespace engine {

const char* role_name(Role r) {
  switch (r) {
    case Role::input: return "input";
    case Role::output: return "output";
    case Role::weight: return "weight";
    default: return "intermediate";
  }
}

uint64_t TensorDesc::rows() const {
  uint64_t n = 1;
  for (size_t i = 0; i + 1 < shape.size(); ++i) n *= shape[i];
  return n;
}

uint64_t TensorDesc::elements() const { return rows() * last(); }

double Attributes::number(const std::string& key, double fallback) const {
  auto it = numbers.find(key);
  return it == numbers.end() ? fallback : it->second;
}

std::string Attributes::string(const std::string& key, const std::string& fallback) const {
  auto it = strings.find(key);
  return it == strings.end() ? fallback : it->second;
}

TensorId Graph::add_tensor(const std::string& name, std::vector<uint32_t> shape, Role role) {
  if (name.empty()) VMP_FAIL("graph: a tensor needs a name");
  if (by_name_.count(name)) VMP_FAIL("graph: tensor '" + name + "' is declared twice");
  for (uint32_t d : shape)
    if (d == 0) VMP_FAIL("graph: tensor '" + name + "' has an empty axis");
  TensorDesc d;
  d.name = name;
  d.shape = std::move(shape);
  d.role = role;
  by_name_[name] = static_cast<uint32_t>(tensors_.size());
  tensors_.push_back(std::move(d));
  written_.push_back(role == Role::input || role == Role::weight);
  return TensorId{static_cast<uint32_t>(tensors_.size() - 1)};
}

TensorId Graph::input(const std::string& n, std::vector<uint32_t> s) { return add_tensor(n, std::move(s), Role::input); }
TensorId Graph::weight(const std::string& n, std::vector<uint32_t> s) { return add_tensor(n, std::move(s), Role::weight); }
TensorId Graph::tensor(const std::string& n, std::vector<uint32_t> s) {
  return add_tensor(n, std::move(s), Role::intermediate);
}

void Graph::mark_output(TensorId t) {
  TensorDesc& d = tensors_.at(t.index);
  if (d.role != Role::intermediate) VMP_FAIL("graph: only an intermediate can become an output ('" + d.name + "')");
  d.role = Role::output;
}

void Graph::add(const std::string& op, std::vector<TensorId> inputs, std::vector<TensorId> outputs, Attributes attrs,
                const std::string& name) {
  const std::string node_name = name.empty() ? op + "#" + std::to_string(nodes_.size()) : name;
  for (TensorId t : inputs) {
    if (t.index >= tensors_.size()) VMP_FAIL("graph: node " + node_name + " reads an unknown tensor");
    if (!written_[t.index])
      VMP_FAIL("graph: node " + node_name + " reads '" + tensors_[t.index].name + "' before any node writes it");
  }
  for (TensorId t : outputs) {
    if (t.index >= tensors_.size()) VMP_FAIL("graph: node " + node_name + " writes an unknown tensor");
    if (written_[t.index])
      VMP_FAIL("graph: node " + node_name + " writes '" + tensors_[t.index].name +
               "', which is an input, a weight or already written");
    written_[t.index] = true;
  }
  nodes_.push_back(Node{op, node_name, std::move(inputs), std::move(outputs), std::move(attrs)});
}

TensorId Graph::find(const std::string& name) const {
  auto it = by_name_.find(name);
  if (it == by_name_.end()) VMP_FAIL("graph: no tensor named '" + name + "'");
  return TensorId{it->second};
}

}  // namespace engine
