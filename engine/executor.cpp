// SPDX-License-Identifier: MIT
#include "engine/executor.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <cstring>

#include "engine/device.h"
#include "engine/error.h"
#include "engine/log.h"
#include "engine/safetensors.h"

namespace engine {
namespace {

struct Range {
  const Buffer* buffer;
  uint64_t begin, end;
};
bool overlaps(const Range& a, const Range& b) { return a.buffer == b.buffer && a.begin < b.end && b.begin < a.end; }
bool overlaps_any(const Range& r, const std::vector<Range>& set) {
  return std::any_of(set.begin(), set.end(), [&](const Range& s) { return overlaps(r, s); });
}

std::vector<float> transpose_padded(const TensorDesc& d, const std::vector<float>& dense) {
  if (d.shape.size() != 2) VMP_FAIL("weight '" + d.name + "': a transposed layout needs a 2-D weight");
  return transposed_layout(dense.data(), d.shape[0], d.shape[1]);
}

}  // namespace

std::vector<float> transposed_layout(const float* weight, uint32_t out, uint32_t in) {
  const uint32_t ld = (out + 3u) & ~3u;
  std::vector<float> t(size_t(in) * ld, 0.f);
  for (uint32_t o = 0; o < out; ++o)
    for (uint32_t i = 0; i < in; ++i) t[size_t(i) * ld + o] = weight[size_t(o) * in + i];
  return t;
}

WeightSource safetensors_weights(const SafetensorsFile& file) {
  return [&file](const TensorDesc& d) {
    std::vector<uint64_t> shape(d.shape.begin(), d.shape.end());
    file.expect(d.name, shape);
    return file.read_f32(d.name);
  };
}

void OpRegistry::add(const std::string& op, OpFactory factory, OpAttributes attributes) {
  ops_[op] = Entry{std::move(factory), std::move(attributes)};
}

const OpRegistry::Entry& OpRegistry::entry(const std::string& op) const {
  auto it = ops_.find(op);
  if (it == ops_.end()) VMP_FAIL("no op named '" + op + "' is registered");
  return it->second;
}

const OpFactory& OpRegistry::get(const std::string& op) const { return entry(op).factory; }
const OpAttributes& OpRegistry::attributes(const std::string& op) const { return entry(op).attributes; }

std::vector<std::string> OpRegistry::names() const {
  std::vector<std::string> n;
  for (const auto& kv : ops_) n.push_back(kv.first);
  return n;
}

void OpRegistry::check_attributes(const Node& n) const {
  const OpAttributes& a = attributes(n.op);
  auto declared = [](const std::vector<std::string>& keys, const std::string& k) {
    return std::find(keys.begin(), keys.end(), k) != keys.end();
  };
  auto takes = [&] {
    std::string t;
    for (const auto& k : a.numbers) t += (t.empty() ? "" : ", ") + k;
    for (const auto& k : a.strings) t += (t.empty() ? "" : ", ") + k + " (text)";
    return t.empty() ? std::string("no attributes") : t;
  };
  for (const auto& kv : n.attrs.numbers)
    if (!declared(a.numbers, kv.first))
      VMP_FAIL(declared(a.strings, kv.first) ? "attribute '" + kv.first + "' is text, given a number"
                                             : "unknown attribute '" + kv.first + "' (" + n.op + " takes " + takes() + ")");
  for (const auto& kv : n.attrs.strings)
    if (!declared(a.strings, kv.first))
      VMP_FAIL(declared(a.numbers, kv.first) ? "attribute '" + kv.first + "' is a number, given text"
                                             : "unknown attribute '" + kv.first + "' (" + n.op + " takes " + takes() + ")");
}

std::vector<float> pad_rows(const TensorDesc& d, const std::vector<float>& dense) {
  if (dense.size() != d.elements())
    VMP_FAIL("tensor '" + d.name + "': " + std::to_string(dense.size()) + " values given, its shape holds " +
             std::to_string(d.elements()));
  const uint32_t last = d.last(), ld = d.row_stride();
  if (last == ld) return dense;
  std::vector<float> out(d.rows() * ld, 0.f);
  for (uint64_t r = 0; r < d.rows(); ++r) std::memcpy(&out[r * ld], &dense[r * last], last * 4);
  return out;
}

std::vector<float> unpad_rows(const TensorDesc& d, const std::vector<float>& padded) {
  const uint32_t last = d.last(), ld = d.row_stride();
  if (last == ld) return padded;
  std::vector<float> out(d.elements());
  for (uint64_t r = 0; r < d.rows(); ++r) std::memcpy(&out[r * last], &padded[r * ld], last * 4);
  return out;
}

Executor::Executor(Device& device, const Graph& graph, const OpRegistry& ops, const WeightSource& weights,
                   ExecutorOptions options)
    : device_(device), graph_(graph), options_(options) {
  if (const char* p = std::getenv("VMP_PROFILE")) options_.profile |= std::strcmp(p, "0") != 0;
  if (graph.nodes().empty()) VMP_FAIL("executor: the graph has no nodes");
  make_kernels(ops);
  place_weights(weights);
  plan_activations();
  // One recorded command buffer (pipelines were created and warmed by the factories).
  const uint32_t steps = static_cast<uint32_t>(graph.nodes().size());
  stream_ = std::make_unique<Stream>(device, options_.profile && device.caps().timestamps ? 2 * steps : 0);
  record();
}

uint64_t Executor::binding_alignment() const {
  return std::max<uint64_t>({256, device_.caps().min_storage_offset_alignment, device_.caps().min_texel_offset_alignment});
}

// One kernel per node; factories check shapes and attributes here, at compile time.
void Executor::make_kernels(const OpRegistry& ops) {
  for (const Node& n : graph_.nodes()) {
    try {
      ops.check_attributes(n);
      kernels_.push_back(ops.get(n.op)(device_, graph_, n));
    } catch (const Error& e) {
      throw Error("node " + n.name + " (" + n.op + "): " + e.what(), e.where(), e.vk_result());
    }
  }

}

// Weights, in the layout their op wants, uploaded once into a few device-local arenas (or handed to
// the ops that pack their own).
void Executor::place_weights(const WeightSource& weights) {
  const auto& nodes = graph_.nodes();
  const auto& tensors = graph_.tensors();
  const uint64_t align = binding_alignment();
  auto aligned = [&](uint64_t b) { return (b + align - 1) / align * align; };
  placed_.resize(tensors.size());
  std::vector<int> layout(tensors.size(), -1);
  auto checked_weight = [&](uint32_t t) {
    std::vector<float> dense = weights(tensors[t]);
    if (dense.size() != tensors[t].elements())
      VMP_FAIL("weight '" + tensors[t].name + "' has " + std::to_string(dense.size()) + " values, the graph needs " +
               std::to_string(tensors[t].elements()));
    return dense;
  };
  for (size_t i = 0; i < nodes.size(); ++i) {
    if (kernels_[i]->owns_weights()) {
      try {
        kernels_[i]->load_weights(device_, [&](size_t j) {
          const uint32_t t = nodes[i].inputs.at(j).index;
          if (tensors[t].role != Role::weight) VMP_FAIL("input " + std::to_string(j) + " is not a weight");
          std::vector<float> v = checked_weight(t);
          weight_bytes_ += v.size() * 4;  // what the op repacks it into is about as large
          return v;
        });
      } catch (const Error& e) {
        throw Error("node " + nodes[i].name + " (" + nodes[i].op + "): " + e.what(), e.where(), e.vk_result());
      }
      continue;
    }
    for (size_t j = 0; j < nodes[i].inputs.size(); ++j) {
      const uint32_t t = nodes[i].inputs[j].index;
      if (tensors[t].role != Role::weight) continue;
      const int want = static_cast<int>(kernels_[i]->weight_layout(j));
      if (layout[t] >= 0 && layout[t] != want)
        VMP_FAIL("weight '" + tensors[t].name + "' is wanted in two layouts (node " + nodes[i].name + ")");
      layout[t] = want;
    }
  }
  std::vector<std::pair<uint32_t, std::vector<float>>> host;
  for (uint32_t t = 0; t < tensors.size(); ++t) {
    if (layout[t] < 0) continue;
    std::vector<float> dense = checked_weight(t);
    host.emplace_back(t, layout[t] == int(WeightLayout::transposed) ? transpose_padded(tensors[t], dense)
                                                                     : pad_rows(tensors[t], dense));
  }
  const uint64_t chunk = std::min<uint64_t>(device_.caps().max_allocation_size, uint64_t(1) << 30);
  std::vector<std::pair<uint64_t, std::vector<size_t>>> arenas;  // size, members of `host`
  for (size_t h = 0; h < host.size(); ++h) {
    const uint64_t b = aligned(texel_friendly_bytes(host[h].second.size() * 4));
    if (b > chunk) VMP_FAIL("weight '" + tensors[host[h].first].name + "' is larger than one device allocation");
    if (arenas.empty() || arenas.back().first + b > chunk) arenas.push_back({0, {}});
    placed_[host[h].first].offset = arenas.back().first;
    placed_[host[h].first].bytes = texel_friendly_bytes(host[h].second.size() * 4);
    arenas.back().first += b;
    arenas.back().second.push_back(h);
  }
  for (auto& a : arenas) {
    weight_arenas_.push_back(std::make_unique<Buffer>(device_, a.first, MemoryKind::device, "weights"));
    for (size_t h : a.second) {
      placed_[host[h].first].buffer = weight_arenas_.back().get();
      device_.upload(*weight_arenas_.back(), placed_[host[h].first].offset, host[h].second.data(),
                    host[h].second.size() * 4);
    }
    weight_bytes_ += a.first;
  }

}

// Lifetimes of inputs, intermediates, outputs and per-node scratch; one plan for all of them, in one
// activation arena.
void Executor::plan_activations() {
  const auto& nodes = graph_.nodes();
  const auto& tensors = graph_.tensors();
  const uint32_t steps = static_cast<uint32_t>(nodes.size());
  std::vector<Lifetime> life;
  std::vector<int> life_of(tensors.size(), -1);
  for (uint32_t t = 0; t < tensors.size(); ++t) {
    if (tensors[t].role == Role::weight) continue;
    life_of[t] = static_cast<int>(life.size());
    Lifetime l;
    l.bytes = texel_friendly_bytes(tensors[t].bytes());
    l.first = l.last = tensors[t].role == Role::input ? 0 : steps;  // set below from the writer
    life.push_back(l);
  }
  for (uint32_t i = 0; i < steps; ++i) {
    for (TensorId o : nodes[i].outputs) life[life_of[o.index]].first = life[life_of[o.index]].last = i;
    for (TensorId in : nodes[i].inputs)
      if (life_of[in.index] >= 0) life[life_of[in.index]].last = std::max(life[life_of[in.index]].last, i);
    const int ip = kernels_[i]->in_place_input();
    if (ip >= 0 && size_t(ip) < nodes[i].inputs.size() && !nodes[i].outputs.empty()) {
      const uint32_t src = nodes[i].inputs[ip].index;
      if (tensors[src].role == Role::intermediate) life[life_of[nodes[i].outputs[0].index]].in_place_of = life_of[src];
    }
  }
  for (uint32_t t = 0; t < tensors.size(); ++t) {
    if (life_of[t] < 0) continue;
    Lifetime& l = life[life_of[t]];
    if (l.first == steps) VMP_FAIL("tensor '" + tensors[t].name + "' is never written");
    if (tensors[t].role == Role::output) l.last = steps - 1;  // read back after the run
  }
  scratch_offsets_.assign(steps, 0);
  std::vector<int> scratch_life(steps, -1);
  for (uint32_t i = 0; i < steps; ++i)
    if (uint64_t b = kernels_[i]->scratch_bytes()) {
      scratch_life[i] = static_cast<int>(life.size());
      life.push_back(Lifetime{i, i, texel_friendly_bytes(b), -1});
    }
  plan_ = plan_memory(life, binding_alignment());
  if (plan_.peak > device_.caps().max_allocation_size)
    VMP_FAIL("executor: " + std::to_string(plan_.peak >> 20) + " MiB of activations exceed one device allocation (" +
             std::to_string(device_.caps().max_allocation_size >> 20) + " MiB); use a smaller batch");
  if (plan_.peak) arena_ = std::make_unique<Buffer>(device_, plan_.peak, MemoryKind::device, "activations");
  for (uint32_t t = 0; t < tensors.size(); ++t)
    if (life_of[t] >= 0)
      placed_[t] = Placed{arena_.get(), plan_.offsets[life_of[t]], texel_friendly_bytes(tensors[t].bytes())};
  for (uint32_t i = 0; i < steps; ++i)
    if (scratch_life[i] >= 0) {
      scratch_offsets_[i] = plan_.offsets[scratch_life[i]];
      kernels_[i]->set_scratch(Binding{arena_.get(), scratch_offsets_[i], kernels_[i]->scratch_bytes()});
    }

}

Executor::~Executor() = default;

Binding Executor::binding_of(uint32_t t) const {
  const Placed& p = placed_[t];
  return Binding{p.buffer, p.offset, p.bytes};
}

void Executor::record() {
  const auto& nodes = graph_.nodes();
  const auto& tensors = graph_.tensors();
  Stream& s = *stream_;
  // Makes the inputs' uploads (earlier transfer submissions) visible to the first readers.
  s.barrier();
  std::vector<Range> unsynced_reads, unsynced_writes;
  const bool stamps = options_.profile && device_.caps().timestamps;
  for (size_t i = 0; i < nodes.size(); ++i) {
    std::vector<BoundTensor> in, out;
    std::vector<Range> reads, writes;
    for (TensorId t : nodes[i].inputs) {
      in.push_back(BoundTensor{&tensors[t.index], binding_of(t.index)});
      if (tensors[t.index].role != Role::weight)
        reads.push_back({in.back().binding.buffer, in.back().binding.offset, in.back().binding.offset + in.back().binding.range});
    }
    for (TensorId t : nodes[i].outputs) {
      out.push_back(BoundTensor{&tensors[t.index], binding_of(t.index)});
      writes.push_back({out.back().binding.buffer, out.back().binding.offset, out.back().binding.offset + out.back().binding.range});
    }
    if (uint64_t b = kernels_[i]->scratch_bytes()) {
      writes.push_back({arena_.get(), scratch_offsets_[i], scratch_offsets_[i] + b});
      reads.push_back(writes.back());
    }
    // Read-after-write, write-after-write and write-after-read hazards against what ran since the
    // last barrier; anything else may overlap in time.
    bool hazard = false;
    for (const Range& r : reads) hazard |= overlaps_any(r, unsynced_writes);
    for (const Range& w : writes) hazard |= overlaps_any(w, unsynced_writes) || overlaps_any(w, unsynced_reads);
    if (hazard) {
      s.barrier();
      ++barriers_;
      unsynced_reads.clear();
      unsynced_writes.clear();
    }
    uint32_t t0 = 0;
    if (stamps) t0 = s.timestamp();
    kernels_[i]->record(s, in, out);
    if (stamps) node_timestamps_.push_back({t0, s.timestamp()});
    if (options_.full_barriers) {
      s.barrier();
      ++barriers_;
    } else {
      unsynced_reads.insert(unsynced_reads.end(), reads.begin(), reads.end());
      unsynced_writes.insert(unsynced_writes.end(), writes.begin(), writes.end());
    }
  }
}

void Executor::set_input(const std::string& name, const std::vector<float>& values) {
  const TensorId t = graph_.find(name);
  const TensorDesc& d = graph_.desc(t);
  if (d.role != Role::input) VMP_FAIL("executor: '" + name + "' is not an input of the graph");
  const std::vector<float> padded = pad_rows(d, values);
  for (float v : values)
    if (!std::isfinite(v)) VMP_FAIL("executor: input '" + name + "' holds NaN or Inf");
  device_.upload(*placed_[t.index].buffer, placed_[t.index].offset, padded.data(), padded.size() * 4);
}

void Executor::set_input_bytes(const std::string& name, const void* bytes, size_t size) {
  const TensorId t = graph_.find(name);
  const TensorDesc& d = graph_.desc(t);
  if (d.role != Role::input) VMP_FAIL("executor: '" + name + "' is not an input of the graph");
  if (d.rows() != 1 || size > d.bytes())
    VMP_FAIL("executor: raw input '" + name + "' must be one row of at least " + std::to_string(size) + " bytes");
  std::vector<uint8_t> padded(d.bytes(), 0);
  std::memcpy(padded.data(), bytes, size);
  device_.upload(*placed_[t.index].buffer, placed_[t.index].offset, padded.data(), padded.size());
}

void Executor::run() {
  stream_->submit_and_wait();
  ran_ = true;
  if (options_.profile && std::getenv("VMP_PROFILE")) log_info("profile:\n" + profile_table());
}

std::vector<float> Executor::output(const std::string& name) const {
  const TensorId t = graph_.find(name);
  const TensorDesc& d = graph_.desc(t);
  if (d.role != Role::output) VMP_FAIL("executor: '" + name + "' is not an output of the graph");
  if (!ran_) VMP_FAIL("executor: output '" + name + "' read before run()");
  std::vector<float> padded(d.rows() * d.row_stride());
  device_.download(*placed_[t.index].buffer, placed_[t.index].offset, padded.data(), padded.size() * 4);
  return unpad_rows(d, padded);
}

std::vector<NodeProfile> Executor::profile() const {
  std::vector<NodeProfile> out;
  if (!ran_ || node_timestamps_.empty()) return out;
  for (size_t i = 0; i < node_timestamps_.size(); ++i)
    out.push_back(NodeProfile{graph_.nodes()[i].name, graph_.nodes()[i].op,
                              stream_->elapsed_ms(node_timestamps_[i].first, node_timestamps_[i].second),
                              kernels_[i]->flops(), kernels_[i]->bytes(),
                              graph_.nodes()[i].outputs.empty() ? std::vector<uint32_t>{}
                                                                : graph_.desc(graph_.nodes()[i].outputs[0]).shape});
  std::sort(out.begin(), out.end(), [](const NodeProfile& a, const NodeProfile& b) { return a.ms > b.ms; });
  return out;
}

std::string Executor::profile_table() const {
  const auto rows = profile();
  if (rows.empty()) return "(no profile: enable ExecutorOptions::profile or VMP_PROFILE=1, and run)\n";
  double total = 0;
  for (const auto& r : rows) total += r.ms;
  std::string s;
  char line[256];
  std::snprintf(line, sizeof line, "%-32s %-16s %-18s %10s %6s %s\n", "node", "op", "output", "ms", "%", "rate");
  s += line;
  for (const auto& r : rows) {
    std::string rate, shape;
    char part[64];
    if (r.flops > 0 && r.ms > 0) std::snprintf(part, sizeof part, "%.2f GFLOP/s", r.flops / (r.ms * 1e6)), rate += part;
    if (r.bytes > 0 && r.ms > 0)
      std::snprintf(part, sizeof part, "%s%.2f GB/s", rate.empty() ? "" : ", ", r.bytes / (r.ms * 1e6)), rate += part;
    for (size_t a = 0; a < r.shape.size(); ++a) shape += (a ? "x" : "") + std::to_string(r.shape[a]);
    std::snprintf(line, sizeof line, "%-32s %-16s %-18s %10.3f %5.1f%% %s\n", r.name.c_str(), r.op.c_str(), shape.c_str(),
                  r.ms, total > 0 ? 100.0 * r.ms / total : 0.0, rate.c_str());
    s += line;
  }
  std::snprintf(line, sizeof line, "%-32s %-16s %-18s %10.3f\n", "total (node time)", "", "", total);
  return s + line;
}

}  // namespace engine
