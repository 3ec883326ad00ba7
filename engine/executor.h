// SPDX-License-Identifier: MIT
// Compile once, run many times: a graph is planned (one activation arena, best-fit, in place where an
// op allows), its weights are uploaded once, its pipelines created and warmed, and one command
// buffer is recorded with a barrier only where a node touches bytes an earlier node wrote (or
// overwrites bytes one read) since the last barrier. run() uploads inputs, submits once, and
// outputs are read back by name.
//
// Thread safety: an Executor is used by one thread at a time. Several executors on one Device are
// independent (each owns its arenas and command buffer) and may run from different threads; the
// Device serialises queue submissions, transfers and its pipeline cache.
#pragma once
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "engine/buffer.h"
#include "engine/graph.h"
#include "engine/op.h"
#include "engine/planner.h"
#include "engine/stream.h"

namespace engine {

class Device;

// Where weight tensors come from: returns the dense [rows, last] floats of a weight, or throws a clear
// error (missing, wrong shape). Called at compile time only.
using WeightSource = std::function<std::vector<float>(const TensorDesc&)>;

class SafetensorsFile;
// Weights by tensor name from a safetensors file, each checked for presence and exact shape.
WeightSource safetensors_weights(const SafetensorsFile& file);

struct ExecutorOptions {
  bool profile = false;        // per-node GPU timestamps (also with VMP_PROFILE=1)
  bool full_barriers = false;  // a barrier after every node: the reference the hazard tracking is tested against
};

struct NodeProfile {
  std::string name, op;
  double ms = 0, flops = 0, bytes = 0;
  std::vector<uint32_t> shape;  // the node's first output
};

class Executor {
 public:
  Executor(Device& device, const Graph& graph, const OpRegistry& ops, const WeightSource& weights,
           ExecutorOptions options = {});
  ~Executor();
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  // Dense row-major values for an input (its element count is checked).
  void set_input(const std::string& name, const std::vector<float>& values);
  // Raw bytes for a one-row input that ops read as words, not floats (video frames for crop_image):
  // no NaN check, the rest of the row zero.
  void set_input_bytes(const std::string& name, const void* bytes, size_t size);
  void run();
  std::vector<float> output(const std::string& name) const;

  const MemoryPlan& plan() const { return plan_; }
  uint32_t barriers() const { return barriers_; }
  // Weight bytes uploaded (for ops that repack their own weights: the bytes they were given).
  uint64_t weight_bytes() const { return weight_bytes_; }
  // Per-node GPU times of the last run (profiling on), slowest first.
  std::vector<NodeProfile> profile() const;
  std::string profile_table() const;

 private:
  struct Placed {
    const Buffer* buffer = nullptr;
    uint64_t offset = 0;
    uint64_t bytes = 0;  // as laid out on the device (a transposed weight differs from desc.bytes())
  };
  // The compile's steps, in order (the constructor runs them).
  void make_kernels(const OpRegistry& ops);
  void place_weights(const WeightSource& weights);
  void plan_activations();
  void record();
  uint64_t binding_alignment() const;
  Binding binding_of(uint32_t tensor) const;

  Device& device_;
  const Graph& graph_;
  ExecutorOptions options_;
  std::vector<std::unique_ptr<OpKernel>> kernels_;
  std::vector<Placed> placed_;
  std::vector<uint64_t> scratch_offsets_;
  MemoryPlan plan_;
  std::unique_ptr<Buffer> arena_;
  std::vector<std::unique_ptr<Buffer>> weight_arenas_;
  std::unique_ptr<Stream> stream_;
  std::vector<std::pair<uint32_t, uint32_t>> node_timestamps_;
  uint32_t barriers_ = 0;
  uint64_t weight_bytes_ = 0;
  bool ran_ = false;
};

// Copies dense [rows, last] values into the row-padded layout of `d` and back.
std::vector<float> pad_rows(const TensorDesc& d, const std::vector<float>& dense);
std::vector<float> unpad_rows(const TensorDesc& d, const std::vector<float>& padded);

}  // namespace engine
