// SPDX-License-Identifier: MIT
// The FlatBuffer walk: a table starts with an int32 offset back to its vtable; the vtable holds its
// own size, the table's size and one uint16 offset per field (0: the field is absent, take the
// default). Offsets to tables, vectors and strings are uint32, relative to where they are stored;
// vectors and strings start with a uint32 length. Field numbers below are the schema's field order.
#include "vmp/io/tflite.h"

#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>

#include "engine/error.h"
#include "engine/safetensors.h"

namespace vmp::tflite {

namespace {

class Reader {
 public:
  Reader(const std::vector<uint8_t>& bytes, const std::string& label) : b_(bytes), label_(label) {}

  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    VMP_FAIL(label_ + ": not a valid TFLite model: " + where + ": " + what);
  }
  void need(uint64_t at, uint64_t size, const std::string& where) const {
    if (at > b_.size() || size > b_.size() - at)
      fail(where, "reaches byte " + std::to_string(at + size) + " of a " + std::to_string(b_.size()) + "-byte file");
  }
  template <class T>
  T read(uint64_t at, const std::string& where) const {
    need(at, sizeof(T), where);
    T v;
    std::memcpy(&v, b_.data() + at, sizeof(T));
    return v;
  }
  uint64_t follow(uint64_t at, const std::string& where) const {  // a uint32 forward offset
    return at + read<uint32_t>(at, where);
  }

  // A table: where it starts and where its vtable is.
  struct Table {
    uint64_t pos = 0, vtable = 0;
    uint16_t vtable_size = 0;
    std::string where;
  };
  Table table(uint64_t pos, const std::string& where) const {
    const int64_t back = read<int32_t>(pos, where);
    const int64_t vt = int64_t(pos) - back;
    if (vt < 0) fail(where, "its vtable lies before the file's start");
    Table t{pos, uint64_t(vt), read<uint16_t>(uint64_t(vt), where + " vtable"), where};
    if (t.vtable_size < 4 || t.vtable_size % 2) fail(where, "vtable size " + std::to_string(t.vtable_size));
    need(t.vtable, t.vtable_size, where + " vtable");
    return t;
  }
  // The field's position, or 0 when absent.
  uint64_t field(const Table& t, int index) const {
    const uint64_t slot = 4 + 2 * uint64_t(index);
    if (slot + 2 > t.vtable_size) return 0;
    const uint16_t off = read<uint16_t>(t.vtable + slot, t.where);
    return off ? t.pos + off : 0;
  }
  template <class T>
  T scalar(const Table& t, int index, T fallback) const {
    const uint64_t at = field(t, index);
    return at ? read<T>(at, t.where + " field " + std::to_string(index)) : fallback;
  }
  bool has(const Table& t, int index) const { return field(t, index) != 0; }
  Table subtable(const Table& t, int index, const std::string& where) const {
    const uint64_t at = field(t, index);
    if (!at) fail(where, "is missing");
    return table(follow(at, where), where);
  }
  // A vector: its first element's position and its length.
  std::pair<uint64_t, uint32_t> vector(const Table& t, int index, size_t element_size, const std::string& where) const {
    const uint64_t at = field(t, index);
    if (!at) return {0, 0};
    const uint64_t start = follow(at, where);
    const uint32_t n = read<uint32_t>(start, where + " length");
    need(start + 4, uint64_t(n) * element_size, where);
    return {start + 4, n};
  }
  template <class T>
  std::vector<T> scalars(const Table& t, int index, const std::string& where) const {
    auto [at, n] = vector(t, index, sizeof(T), where);
    std::vector<T> out(n);
    if (n) std::memcpy(out.data(), b_.data() + at, size_t(n) * sizeof(T));
    return out;
  }
  std::vector<Table> tables(const Table& t, int index, const std::string& where) const {
    auto [at, n] = vector(t, index, 4, where);
    std::vector<Table> out;
    out.reserve(n);
    for (uint32_t i = 0; i < n; ++i) {
      const std::string w = where + "[" + std::to_string(i) + "]";
      out.push_back(table(follow(at + 4 * uint64_t(i), w), w));
    }
    return out;
  }
  std::string string(const Table& t, int index, const std::string& where) const {
    auto [at, n] = vector(t, index, 1, where);
    return n ? std::string(reinterpret_cast<const char*>(b_.data() + at), n) : std::string();
  }

 private:
  const std::vector<uint8_t>& b_;
  const std::string& label_;
};

// Options tables by BuiltinOptions type: Conv2DOptions 1, DepthwiseConv2DOptions 2, Pool2DOptions 5,
// ConcatenationOptions 10, AddOptions 11, ResizeBilinearOptions 15, ReshapeOptions 17,
// DepthToSpaceOptions 94. Others are kept by type only.
Options read_options(const Reader& r, const Reader::Table& t, int32_t type) {
  Options o;
  switch (type) {
    case 1:
      o.padding = r.scalar<int8_t>(t, 0, 0);
      o.stride_w = r.scalar<int32_t>(t, 1, 0);
      o.stride_h = r.scalar<int32_t>(t, 2, 0);
      o.activation = r.scalar<int8_t>(t, 3, 0);
      o.dilation_w = r.scalar<int32_t>(t, 4, 1);
      o.dilation_h = r.scalar<int32_t>(t, 5, 1);
      break;
    case 2:
      o.padding = r.scalar<int8_t>(t, 0, 0);
      o.stride_w = r.scalar<int32_t>(t, 1, 0);
      o.stride_h = r.scalar<int32_t>(t, 2, 0);
      o.depth_multiplier = r.scalar<int32_t>(t, 3, 0);
      o.activation = r.scalar<int8_t>(t, 4, 0);
      o.dilation_w = r.scalar<int32_t>(t, 5, 1);
      o.dilation_h = r.scalar<int32_t>(t, 6, 1);
      break;
    case 5:
      o.padding = r.scalar<int8_t>(t, 0, 0);
      o.stride_w = r.scalar<int32_t>(t, 1, 0);
      o.stride_h = r.scalar<int32_t>(t, 2, 0);
      o.filter_w = r.scalar<int32_t>(t, 3, 0);
      o.filter_h = r.scalar<int32_t>(t, 4, 0);
      o.activation = r.scalar<int8_t>(t, 5, 0);
      break;
    case 10:
      o.axis = r.scalar<int32_t>(t, 0, 0);
      o.activation = r.scalar<int8_t>(t, 1, 0);
      break;
    case 11:
      o.activation = r.scalar<int8_t>(t, 0, 0);
      break;
    case 15:
      o.align_corners = r.scalar<uint8_t>(t, 2, 0) != 0;
      o.half_pixel_centers = r.scalar<uint8_t>(t, 3, 0) != 0;
      break;
    case 17:
      o.new_shape = r.scalars<int32_t>(t, 0, t.where + " new_shape");
      break;
    case 94:
      o.block_size = r.scalar<int32_t>(t, 0, 0);
      break;
    default:
      break;
  }
  return o;
}

// SparseIndexVector union: Int32Vector 1, Uint16Vector 2, Uint8Vector 3, each a table whose field
// 0 is the values.
std::vector<int32_t> index_vector(const Reader& r, const Reader::Table& t, int type_field, const std::string& where) {
  const uint8_t type = r.scalar<uint8_t>(t, type_field, 0);
  if (type == 0) return {};
  const Reader::Table v = r.subtable(t, type_field + 1, where);
  std::vector<int32_t> out;
  if (type == 1) return r.scalars<int32_t>(v, 0, where);
  if (type == 2) {
    for (uint16_t x : r.scalars<uint16_t>(v, 0, where)) out.push_back(x);
  } else if (type == 3) {
    for (uint8_t x : r.scalars<uint8_t>(v, 0, where)) out.push_back(x);
  } else {
    r.fail(where, "unknown index vector type " + std::to_string(type));
  }
  return out;
}

Sparsity read_sparsity(const Reader& r, const Reader::Table& t, const std::string& where) {
  Sparsity s;
  s.traversal_order = r.scalars<int32_t>(t, 0, where + " traversal_order");
  s.block_map = r.scalars<int32_t>(t, 1, where + " block_map");
  int i = 0;
  for (const Reader::Table& d : r.tables(t, 2, where + " dim_metadata")) {
    const std::string w = where + " dim " + std::to_string(i++);
    DimensionMetadata m;
    m.sparse = r.scalar<int8_t>(d, 0, 0) != 0;
    m.dense_size = r.scalar<int32_t>(d, 1, 0);
    if (m.sparse) {
      m.segments = index_vector(r, d, 2, w + " array_segments");
      m.indices = index_vector(r, d, 4, w + " array_indices");
    }
    s.dims.push_back(std::move(m));
  }
  return s;
}

}  // namespace

const char* type_name(int32_t type) {
  switch (type) {
    case float32: return "FLOAT32";
    case float16: return "FLOAT16";
    case int32: return "INT32";
    case uint8: return "UINT8";
    case int64: return "INT64";
    case int8: return "INT8";
    default: return "an unsupported type";
  }
}

size_t type_size(int32_t type) {
  switch (type) {
    case float32: case int32: return 4;
    case float16: return 2;
    case uint8: case int8: return 1;
    case int64: return 8;
    default: return 0;
  }
}

std::string builtin_name(int32_t code) {
  switch (code) {
    case ADD: return "ADD";
    case CONCATENATION: return "CONCATENATION";
    case CONV_2D: return "CONV_2D";
    case DEPTHWISE_CONV_2D: return "DEPTHWISE_CONV_2D";
    case DEPTH_TO_SPACE: return "DEPTH_TO_SPACE";
    case DEQUANTIZE: return "DEQUANTIZE";
    case LOGISTIC: return "LOGISTIC";
    case MAX_POOL_2D: return "MAX_POOL_2D";
    case RELU: return "RELU";
    case RELU6: return "RELU6";
    case RESHAPE: return "RESHAPE";
    case RESIZE_BILINEAR: return "RESIZE_BILINEAR";
    case PAD: return "PAD";
    case DENSIFY: return "DENSIFY";
    default: return "op " + std::to_string(code);
  }
}

Model parse_model(std::vector<uint8_t> bytes, const std::string& label) {
  Model m;
  m.label = label;
  m.bytes = std::move(bytes);
  const Reader r(m.bytes, m.label);
  if (m.bytes.size() < 8) r.fail("header", "the file has " + std::to_string(m.bytes.size()) + " bytes");
  if (std::memcmp(m.bytes.data() + 4, "TFL3", 4) != 0) r.fail("header", "no TFL3 file identifier at bytes 4-8");
  // Model: version 0, operator_codes 1, subgraphs 2, description 3, buffers 4.
  const Reader::Table model = r.table(r.follow(0, "root"), "Model");
  m.version = r.scalar<uint32_t>(model, 0, 0);
  if (m.version != 3) r.fail("Model", "schema version " + std::to_string(m.version) + " (vmp reads version 3)");
  m.description = r.string(model, 3, "Model.description");

  // OperatorCode: deprecated_builtin_code 0 (int8), custom_code 1, version 2, builtin_code 3 (int32).
  struct Code {
    int32_t builtin;
    std::string custom;
    int32_t version;
  };
  std::vector<Code> codes;
  for (const Reader::Table& c : r.tables(model, 1, "Model.operator_codes")) {
    const int32_t deprecated = r.scalar<int8_t>(c, 0, 0);
    const int32_t builtin = r.scalar<int32_t>(c, 3, 0);
    // Files from before builtin_code existed carry the code only in the deprecated byte.
    codes.push_back({std::max(deprecated, builtin), r.string(c, 1, c.where + ".custom_code"), r.scalar<int32_t>(c, 2, 1)});
  }

  // Buffer: data 0 ([ubyte]), offset 1 and size 2 (uint64, from the file's start, for large models).
  for (const Reader::Table& b : r.tables(model, 4, "Model.buffers")) {
    Model::Span s;
    auto [at, n] = r.vector(b, 0, 1, b.where + ".data");
    if (n) {
      s = {at, n};
    } else if (r.has(b, 1)) {
      s.offset = r.scalar<uint64_t>(b, 1, 0);
      s.size = r.scalar<uint64_t>(b, 2, 0);
      r.need(s.offset, s.size, b.where + " (offset, size)");
    }
    m.buffers.push_back(s);
  }

  const std::vector<Reader::Table> subgraphs = r.tables(model, 2, "Model.subgraphs");
  if (subgraphs.empty()) r.fail("Model.subgraphs", "the model has no subgraph");
  // SubGraph: tensors 0, inputs 1, outputs 2, operators 3, name 4. vmp runs the first (main) one.
  const Reader::Table& g = subgraphs[0];
  int ti = 0;
  for (const Reader::Table& t : r.tables(g, 0, "SubGraph.tensors")) {
    // Tensor: shape 0, type 1, buffer 2, name 3, quantization 4, is_variable 5, sparsity 6.
    const std::string where = "tensor " + std::to_string(ti++);
    Tensor x;
    x.shape = r.scalars<int32_t>(t, 0, where + " shape");
    x.type = r.scalar<int8_t>(t, 1, 0);
    x.buffer = r.scalar<uint32_t>(t, 2, 0);
    x.name = r.string(t, 3, where + " name");
    if (x.buffer >= m.buffers.size() && !(x.buffer == 0 && m.buffers.empty()))
      r.fail(where + " ('" + x.name + "')", "buffer " + std::to_string(x.buffer) + " of " +
                                                std::to_string(m.buffers.size()));
    if (r.has(t, 6)) {
      x.has_sparsity = true;
      x.sparsity = read_sparsity(r, r.subtable(t, 6, where + " sparsity"), where + " ('" + x.name + "') sparsity");
    }
    m.tensors.push_back(std::move(x));
  }
  auto check_indices = [&](const std::vector<int32_t>& v, const std::string& where, bool optional) {
    for (int32_t i : v)
      if ((i < 0 && !(optional && i == -1)) || i >= int32_t(m.tensors.size()))
        r.fail(where, "tensor index " + std::to_string(i) + " of " + std::to_string(m.tensors.size()));
  };
  m.inputs = r.scalars<int32_t>(g, 1, "SubGraph.inputs");
  m.outputs = r.scalars<int32_t>(g, 2, "SubGraph.outputs");
  check_indices(m.inputs, "SubGraph.inputs", false);
  check_indices(m.outputs, "SubGraph.outputs", false);
  int oi = 0;
  for (const Reader::Table& o : r.tables(g, 3, "SubGraph.operators")) {
    // Operator: opcode_index 0, inputs 1, outputs 2, builtin_options_type 3, builtin_options 4.
    const std::string where = "operator " + std::to_string(oi++);
    Operator op;
    const uint32_t code = r.scalar<uint32_t>(o, 0, 0);
    if (code >= codes.size())
      r.fail(where, "opcode index " + std::to_string(code) + " of " + std::to_string(codes.size()));
    op.builtin = codes[code].builtin;
    op.custom_code = codes[code].custom;
    op.version = codes[code].version;
    op.inputs = r.scalars<int32_t>(o, 1, where + " inputs");
    op.outputs = r.scalars<int32_t>(o, 2, where + " outputs");
    check_indices(op.inputs, where + " (" + builtin_name(op.builtin) + ") inputs", true);
    check_indices(op.outputs, where + " (" + builtin_name(op.builtin) + ") outputs", false);
    op.options_type = r.scalar<uint8_t>(o, 3, 0);
    if (op.options_type != 0 && r.has(o, 4))
      op.options = read_options(r, r.subtable(o, 4, where + " options"), op.options_type);
    m.operators.push_back(std::move(op));
  }
  return m;
}

Model read_model(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) VMP_FAIL(path + ": cannot open the TFLite model");
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return parse_model(std::move(bytes), path);
}

const Tensor& Model::tensor(int32_t index) const {
  if (index < 0 || index >= int32_t(tensors.size()))
    VMP_FAIL(label + ": tensor index " + std::to_string(index) + " of " + std::to_string(tensors.size()));
  return tensors[size_t(index)];
}

uint64_t Model::elements(const Tensor& t) const {
  uint64_t n = 1;
  for (int32_t d : t.shape) {
    if (d <= 0) VMP_FAIL(label + ": tensor '" + t.name + "' has a dimension of " + std::to_string(d));
    n *= uint64_t(d);
    if (n > (uint64_t(1) << 40)) VMP_FAIL(label + ": tensor '" + t.name + "' is too large");
  }
  return n;
}

bool Model::is_constant(const Tensor& t) const { return t.buffer < buffers.size() && buffers[t.buffer].size > 0; }

const uint8_t* Model::data(const Tensor& t, uint64_t* size) const {
  *size = 0;
  if (!is_constant(t)) return nullptr;
  const Span& s = buffers[t.buffer];
  if (!t.has_sparsity) {
    const size_t es = type_size(t.type);
    if (!es) VMP_FAIL(label + ": tensor '" + t.name + "' is " + type_name(t.type));
    if (s.size != elements(t) * es)
      VMP_FAIL(label + ": tensor '" + t.name + "' holds " + std::to_string(s.size) + " bytes; its shape and type need " +
               std::to_string(elements(t) * es));
  }
  *size = s.size;
  return bytes.data() + s.offset;
}

std::vector<int32_t> Model::int32_values(int32_t index) const {
  const Tensor& t = tensor(index);
  if (t.type != int32 || !is_constant(t) || t.has_sparsity)
    VMP_FAIL(label + ": tensor '" + t.name + "' must be a dense INT32 constant");
  uint64_t size = 0;
  const uint8_t* p = data(t, &size);
  std::vector<int32_t> v(size / 4);
  std::memcpy(v.data(), p, size);
  return v;
}

std::vector<float> Model::float_values(int32_t index) const {
  const Tensor& t = tensor(index);
  if ((t.type != float32 && t.type != float16) || !is_constant(t))
    VMP_FAIL(label + ": tensor '" + t.name + "' must be a FLOAT32 or FLOAT16 constant");
  uint64_t size = 0;
  const uint8_t* p = data(t, &size);
  const size_t es = type_size(t.type);
  if (size % es) VMP_FAIL(label + ": tensor '" + t.name + "' holds a partial element");
  std::vector<float> v(size / es);
  for (size_t i = 0; i < v.size(); ++i) {
    if (t.type == float32) {
      std::memcpy(&v[i], p + 4 * i, 4);
    } else {
      uint16_t h;
      std::memcpy(&h, p + 2 * i, 2);
      v[i] = engine::half_to_float(h);
    }
  }
  if (!t.has_sparsity) return v;
  return densify(t.sparsity, t.shape, v, label + ": tensor '" + t.name + "'");
}

std::vector<float> densify(const Sparsity& s, const std::vector<int32_t>& shape, const std::vector<float>& values,
                           const std::string& what) {
  const size_t n = shape.size(), levels = s.dims.size();
  if (s.traversal_order.size() != levels || levels < n || levels - n != s.block_map.size())
    VMP_FAIL(what + ": sparsity has " + std::to_string(levels) + " levels, " + std::to_string(s.traversal_order.size()) +
             " traversal entries and " + std::to_string(s.block_map.size()) + " blocked dims for a rank-" +
             std::to_string(n) + " shape");
  uint64_t total = 1;
  for (int32_t d : shape) {
    if (d <= 0) VMP_FAIL(what + ": a dimension of " + std::to_string(d));
    total *= uint64_t(d);
    if (total > (uint64_t(1) << 26)) VMP_FAIL(what + ": too large to densify (more than 2^26 values)");
  }
  // Each expanded dim's size: original dims (blocked ones count blocks), then the blocks' inner dims.
  std::vector<int64_t> block_size(n, 1);
  std::vector<int> block_of(n, -1);
  for (size_t k = 0; k < s.block_map.size(); ++k) {
    const int32_t d = s.block_map[k];
    if (d < 0 || size_t(d) >= n || block_of[size_t(d)] >= 0) VMP_FAIL(what + ": bad block_map entry " + std::to_string(d));
    block_of[size_t(d)] = int(k);
  }
  std::vector<bool> seen(levels, false);
  for (size_t l = 0; l < levels; ++l) {
    const int32_t e = s.traversal_order[l];
    if (e < 0 || size_t(e) >= levels || seen[size_t(e)]) VMP_FAIL(what + ": bad traversal_order entry " + std::to_string(e));
    seen[size_t(e)] = true;
  }
  for (size_t k = 0; k < s.block_map.size(); ++k) {
    // The inner block dim's size is its level's dense_size.
    for (size_t l = 0; l < levels; ++l)
      if (size_t(s.traversal_order[l]) == n + k) {
        if (s.dims[l].sparse || s.dims[l].dense_size <= 0) VMP_FAIL(what + ": a block dim must be dense");
        block_size[size_t(s.block_map[k])] = s.dims[l].dense_size;
      }
  }
  for (size_t d = 0; d < n; ++d)
    if (shape[d] % block_size[d]) VMP_FAIL(what + ": dim " + std::to_string(d) + " is not a multiple of its block");
  std::vector<float> dense(total, 0.f);
  std::vector<int64_t> coord(levels, 0);
  uint64_t visited = 0;
  std::function<void(size_t, int64_t)> walk = [&](size_t level, int64_t parent) {
    if (level == levels) {
      if (parent < 0 || uint64_t(parent) >= values.size())
        VMP_FAIL(what + ": value " + std::to_string(parent) + " of " + std::to_string(values.size()));
      uint64_t at = 0;
      for (size_t d = 0; d < n; ++d) {
        int64_t c = coord[d];
        if (block_of[d] >= 0) c = c * block_size[d] + coord[n + size_t(block_of[d])];
        if (c < 0 || c >= shape[d]) VMP_FAIL(what + ": an index outside dim " + std::to_string(d));
        at = at * uint64_t(shape[d]) + uint64_t(c);
      }
      dense[at] = values[size_t(parent)];
      if (++visited > values.size()) VMP_FAIL(what + ": more entries than values");
      return;
    }
    const DimensionMetadata& m = s.dims[level];
    const size_t e = size_t(s.traversal_order[level]);
    if (!m.sparse) {
      if (m.dense_size <= 0) VMP_FAIL(what + ": level " + std::to_string(level) + " has dense size " + std::to_string(m.dense_size));
      for (int64_t i = 0; i < m.dense_size; ++i) {
        coord[e] = i;
        walk(level + 1, parent * m.dense_size + i);
      }
    } else {
      if (parent < 0 || size_t(parent) + 1 >= m.segments.size())
        VMP_FAIL(what + ": level " + std::to_string(level) + " has too few segments");
      const int64_t begin = m.segments[size_t(parent)], end = m.segments[size_t(parent) + 1];
      if (begin < 0 || end < begin || size_t(end) > m.indices.size())
        VMP_FAIL(what + ": level " + std::to_string(level) + " has a bad segment");
      for (int64_t j = begin; j < end; ++j) {
        coord[e] = m.indices[size_t(j)];
        walk(level + 1, j);
      }
    }
  };
  walk(0, 0);
  return dense;
}

}  // namespace vmp::tflite
