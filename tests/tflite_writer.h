// SPDX-License-Identifier: MIT
// A minimal writer of TFLite FlatBuffers, for tests: small models built in code (a convolution, a
// PAD, a DEQUANTIZE of fp16 weights, a DENSIFY of a block-sparse constant...) to check the reader and
// the converter on exact expectations, to make the fuzz target's seed inputs, and to break files in
// precise ways. It writes the subset of the schema vmp/io/tflite.h reads. Objects are laid out after
// the fields that point at them (FlatBuffer offsets are unsigned and point forward); vtables sit just
// before their tables.
#pragma once
#include <cstdint>
#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

namespace vmp_test {

struct TfliteTensorSpec {
  std::vector<int32_t> shape;
  int8_t type = 0;  // TensorType
  uint32_t buffer = 0;
  std::string name;
  // Block-sparse layout (SparsityParameters), when traversal_order is not empty.
  std::vector<int32_t> traversal_order, block_map;
  struct Dim {
    bool sparse = false;
    int32_t dense_size = 0;
    std::vector<int32_t> segments, indices;  // written as Int32Vector
  };
  std::vector<Dim> dims;
};

struct TfliteOpSpec {
  int32_t builtin = 0;
  std::vector<int32_t> inputs, outputs;
  uint8_t options_type = 0;  // BuiltinOptions union type, 0 for none
  // The options table's fields in schema order: each an int32 (written as int8 where the schema
  // has a byte: padding and activations), by field index.
  std::vector<std::pair<int, int32_t>> int_fields, byte_fields;
};

struct TfliteModelSpec {
  std::vector<TfliteTensorSpec> tensors;
  std::vector<TfliteOpSpec> ops;
  std::vector<int32_t> inputs, outputs;
  std::vector<std::vector<uint8_t>> buffers;  // buffer 0 is conventionally empty
  uint32_t version = 3;
};

class FlatWriter {
 public:
  std::vector<uint8_t> bytes;
  size_t pos() const { return bytes.size(); }
  void align(size_t a) {
    while (bytes.size() % a) bytes.push_back(0);
  }
  template <class T>
  size_t put(T v) {
    align(sizeof(T));
    const size_t at = bytes.size();
    bytes.resize(at + sizeof(T));
    std::memcpy(bytes.data() + at, &v, sizeof(T));
    return at;
  }
  void patch(size_t slot, size_t target) {  // a uint32 forward offset from `slot` to `target`
    const uint32_t rel = static_cast<uint32_t>(target - slot);
    std::memcpy(bytes.data() + slot, &rel, 4);
  }
  // A table whose fields are (index, size in bytes, value); returns where it starts and each offset
  // field's slot (size 0 marks an offset field, patched later), in the order given.
  struct Field {
    int index;
    int size;
    int64_t value;
  };
  struct Table {
    size_t start = 0;
    std::vector<size_t> slots;
  };
  Table table(const std::vector<Field>& fields) {
    int max_index = -1;
    for (const Field& f : fields) max_index = std::max(max_index, f.index);
    // Table layout: soffset, then each field 8-byte aligned inside the table, in the order given.
    std::vector<uint16_t> field_off(size_t(max_index + 1), 0);
    uint16_t table_size = 4;
    std::vector<uint16_t> at(fields.size());
    for (size_t i = 0; i < fields.size(); ++i) {
      const int sz = fields[i].size == 0 ? 4 : fields[i].size;
      while (table_size % sz) ++table_size;
      at[i] = table_size;
      field_off[size_t(fields[i].index)] = table_size;
      table_size = uint16_t(table_size + sz);
    }
    align(4);
    const size_t vt = put<uint16_t>(uint16_t(4 + 2 * field_off.size()));
    put<uint16_t>(table_size);
    for (uint16_t o : field_off) put<uint16_t>(o);
    align(8);
    const size_t start = pos();
    bytes.resize(start + table_size, 0);
    const int32_t back = int32_t(start - vt);
    std::memcpy(bytes.data() + start, &back, 4);
    Table t{start, {}};
    for (size_t i = 0; i < fields.size(); ++i) {
      const Field& f = fields[i];
      if (f.size == 0) {
        t.slots.push_back(start + at[i]);
        continue;
      }
      std::memcpy(bytes.data() + start + at[i], &f.value, size_t(f.size));  // little-endian low bytes
    }
    return t;
  }
  template <class T>
  size_t vector(const std::vector<T>& v) {  // int32 or byte elements; returns the length word's place
    static_assert(sizeof(T) <= 4, "vectors of 1-, 2- or 4-byte elements");
    align(4);
    const size_t start = put<uint32_t>(static_cast<uint32_t>(v.size()));
    for (const T& x : v) {
      const size_t at = bytes.size();
      bytes.resize(at + sizeof(T));
      std::memcpy(bytes.data() + at, &x, sizeof(T));
    }
    return start;
  }
  size_t string(const std::string& s) {
    align(4);
    const size_t start = put<uint32_t>(static_cast<uint32_t>(s.size()));
    bytes.insert(bytes.end(), s.begin(), s.end());
    bytes.push_back(0);
    return start;
  }
  // A vector of offsets whose targets are written later: returns the slots.
  std::vector<size_t> offsets(size_t n, size_t* start) {
    align(4);
    *start = put<uint32_t>(static_cast<uint32_t>(n));
    std::vector<size_t> slots;
    for (size_t i = 0; i < n; ++i) slots.push_back(put<uint32_t>(0));
    return slots;
  }
};

inline std::vector<uint8_t> write_tflite(const TfliteModelSpec& m) {
  FlatWriter w;
  w.put<uint32_t>(0);                                   // root offset, patched
  w.bytes.insert(w.bytes.end(), {'T', 'F', 'L', '3'});  // file identifier
  auto table = [&](const std::vector<FlatWriter::Field>& f, size_t* start) {
    FlatWriter::Table t = w.table(f);
    *start = t.start;
    return t.slots;
  };
  // Model: version 0, operator_codes 1, subgraphs 2, description 3, buffers 4.
  size_t model = 0;
  auto mslots = table({{0, 4, m.version}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}, {4, 0, 0}}, &model);
  w.patch(0, model);
  // Operator codes: one per distinct builtin, in first-use order.
  std::vector<int32_t> codes;
  for (const auto& op : m.ops)
    if (std::find(codes.begin(), codes.end(), op.builtin) == codes.end()) codes.push_back(op.builtin);
  size_t vstart = 0;
  auto code_slots = w.offsets(codes.size(), &vstart);
  w.patch(mslots[0], vstart);
  for (size_t i = 0; i < codes.size(); ++i) {
    size_t t = 0;
    table({{0, 1, codes[i] < 127 ? codes[i] : 127}, {2, 4, 1}, {3, 4, codes[i]}}, &t);
    w.patch(code_slots[i], t);
  }
  // One subgraph: tensors 0, inputs 1, outputs 2, operators 3, name 4.
  auto sg_slots = w.offsets(1, &vstart);
  w.patch(mslots[1], vstart);
  size_t sg = 0;
  auto gslots = table({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}}, &sg);
  w.patch(sg_slots[0], sg);
  auto tensor_slots = w.offsets(m.tensors.size(), &vstart);
  w.patch(gslots[0], vstart);
  for (size_t i = 0; i < m.tensors.size(); ++i) {
    const TfliteTensorSpec& t = m.tensors[i];
    size_t ts = 0;
    const bool sparse = !t.traversal_order.empty();
    std::vector<FlatWriter::Field> f = {{0, 0, 0}, {1, 1, t.type}, {2, 4, t.buffer}, {3, 0, 0}};
    if (sparse) f.push_back({6, 0, 0});
    auto s = table(f, &ts);
    w.patch(tensor_slots[i], ts);
    w.patch(s[0], w.vector(t.shape));
    w.patch(s[1], w.string(t.name));
    if (sparse) {
      size_t sp = 0;
      auto ss = table({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, &sp);
      w.patch(s[2], sp);
      w.patch(ss[0], w.vector(t.traversal_order));
      w.patch(ss[1], w.vector(t.block_map));
      auto dim_slots = w.offsets(t.dims.size(), &vstart);
      w.patch(ss[2], vstart);
      for (size_t d = 0; d < t.dims.size(); ++d) {
        const auto& dm = t.dims[d];
        size_t dt = 0;
        std::vector<FlatWriter::Field> df = {{0, 1, dm.sparse ? 1 : 0}, {1, 4, dm.dense_size}};
        if (dm.sparse) df.insert(df.end(), {{2, 1, 1}, {3, 0, 0}, {4, 1, 1}, {5, 0, 0}});
        auto ds = table(df, &dt);
        w.patch(dim_slots[d], dt);
        if (dm.sparse) {
          for (int k = 0; k < 2; ++k) {
            size_t vt = 0;
            auto vs = table({{0, 0, 0}}, &vt);
            w.patch(ds[size_t(k)], vt);
            w.patch(vs[0], w.vector(k == 0 ? dm.segments : dm.indices));
          }
        }
      }
    }
  }
  w.patch(gslots[1], w.vector(m.inputs));
  w.patch(gslots[2], w.vector(m.outputs));
  auto op_slots = w.offsets(m.ops.size(), &vstart);
  w.patch(gslots[3], vstart);
  for (size_t i = 0; i < m.ops.size(); ++i) {
    const TfliteOpSpec& op = m.ops[i];
    const int32_t code = int32_t(std::find(codes.begin(), codes.end(), op.builtin) - codes.begin());
    std::vector<FlatWriter::Field> f = {{0, 4, code}, {1, 0, 0}, {2, 0, 0}};
    if (op.options_type) f.insert(f.end(), {{3, 1, op.options_type}, {4, 0, 0}});
    size_t ot = 0;
    auto s = table(f, &ot);
    w.patch(op_slots[i], ot);
    w.patch(s[0], w.vector(op.inputs));
    w.patch(s[1], w.vector(op.outputs));
    if (op.options_type) {
      std::vector<FlatWriter::Field> of;
      for (auto [idx, v] : op.byte_fields) of.push_back({idx, 1, v});
      for (auto [idx, v] : op.int_fields) of.push_back({idx, 4, v});
      size_t optab = 0;
      table(of, &optab);
      w.patch(s[2], optab);
    }
  }
  w.patch(mslots[2], w.string("vmp test model"));
  // Buffers: data 0.
  auto buf_slots = w.offsets(m.buffers.size(), &vstart);
  w.patch(mslots[3], vstart);
  for (size_t i = 0; i < m.buffers.size(); ++i) {
    size_t bt = 0;
    auto s = table({{0, 0, 0}}, &bt);
    w.patch(buf_slots[i], bt);
    w.align(16);
    w.patch(s[0], w.vector(m.buffers[i]));
  }
  return w.bytes;
}

}  // namespace vmp_test
