// SPDX-License-Identifier: MIT
#include "engine/safetensors.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "engine/error.h"

namespace engine {
namespace {

// A header larger than this is not a model file but a corrupt length field.
constexpr uint64_t kMaxHeader = uint64_t(100) << 20;

std::string shape_text(const std::vector<uint64_t>& s) {
  std::string t = "[";
  for (size_t i = 0; i < s.size(); ++i) t += (i ? ", " : "") + std::to_string(s[i]);
  return t + "]";
}

bool parse_dtype(const std::string& s, DType& out) {
  static const std::map<std::string, DType> names = {{"F32", DType::f32}, {"F16", DType::f16}, {"BF16", DType::bf16},
                                                     {"I32", DType::i32}, {"I64", DType::i64}, {"U8", DType::u8}};
  auto it = names.find(s);
  if (it == names.end()) return false;
  out = it->second;
  return true;
}

}  // namespace

const char* dtype_name(DType t) {
  switch (t) {
    case DType::f32: return "F32";
    case DType::f16: return "F16";
    case DType::bf16: return "BF16";
    case DType::i32: return "I32";
    case DType::i64: return "I64";
    default: return "U8";
  }
}

size_t dtype_size(DType t) {
  switch (t) {
    case DType::f32: case DType::i32: return 4;
    case DType::f16: case DType::bf16: return 2;
    case DType::i64: return 8;
    default: return 1;
  }
}

uint64_t TensorInfo::elements() const {
  uint64_t n = 1;
  for (uint64_t d : shape) n *= d;
  return n;
}

float half_to_float(uint16_t h) {
  const uint32_t sign = uint32_t(h & 0x8000u) << 16, exp = (h >> 10) & 0x1Fu, mant = h & 0x3FFu;
  uint32_t bits;
  if (exp == 0) {
    if (mant == 0) {
      bits = sign;
    } else {  // subnormal: renormalise
      int e = -1;
      uint32_t m = mant;
      do {
        ++e;
        m <<= 1;
      } while (!(m & 0x400u));
      bits = sign | uint32_t(127 - 15 - e) << 23 | (m & 0x3FFu) << 13;
    }
  } else if (exp == 31) {
    bits = sign | 0x7F800000u | mant << 13;
  } else {
    bits = sign | (exp + 127 - 15) << 23 | mant << 13;
  }
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

SafetensorsFile::SafetensorsFile(const std::string& path) : path_(path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) VMP_FAIL(path + ": cannot open (" + std::strerror(errno) + ")");
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    VMP_FAIL(path + ": cannot stat");
  }
  size_ = static_cast<uint64_t>(st.st_size);
  if (size_ > 0) {
    void* m = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
    if (m == MAP_FAILED) {
      ::close(fd);
      VMP_FAIL(path + ": cannot memory-map (" + std::strerror(errno) + ")");
    }
    mapping_ = m;
    data_ = static_cast<const uint8_t*>(m);
  }
  ::close(fd);
  try {
    parse();
  } catch (...) {
    if (mapping_) ::munmap(mapping_, size_);
    mapping_ = nullptr;
    throw;
  }
}

SafetensorsFile SafetensorsFile::from_bytes(std::vector<uint8_t> bytes, const std::string& label) {
  SafetensorsFile f;
  f.path_ = label;
  f.owned_ = std::move(bytes);
  f.data_ = f.owned_.data();
  f.size_ = f.owned_.size();
  f.parse();
  return f;
}

SafetensorsFile::SafetensorsFile(SafetensorsFile&& o) noexcept
    : path_(std::move(o.path_)),
      data_(o.data_),
      size_(o.size_),
      data_start_(o.data_start_),
      mapping_(o.mapping_),
      owned_(std::move(o.owned_)),
      tensors_(std::move(o.tensors_)),
      index_(std::move(o.index_)),
      metadata_(std::move(o.metadata_)) {
  if (!mapping_) data_ = owned_.data();
  o.mapping_ = nullptr;
  o.data_ = nullptr;
}

SafetensorsFile::~SafetensorsFile() {
  if (mapping_) ::munmap(mapping_, size_);
}

void SafetensorsFile::parse() {
  if (size_ < 8) VMP_FAIL(path_ + ": truncated: " + std::to_string(size_) + " bytes, not even the 8-byte header length");
  uint64_t header_len = 0;
  for (int i = 7; i >= 0; --i) header_len = header_len << 8 | data_[i];
  if (header_len > kMaxHeader || header_len > size_ - 8)
    VMP_FAIL(path_ + ": header length " + std::to_string(header_len) + " runs past the end of the file (" +
             std::to_string(size_) + " bytes)");
  data_start_ = 8 + header_len;
  const uint64_t data_size = size_ - data_start_;
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(data_ + 8, data_ + 8 + header_len);
  } catch (const std::exception& e) {
    VMP_FAIL(path_ + ": header is not valid JSON (" + e.what() + ")");
  }
  if (!header.is_object()) VMP_FAIL(path_ + ": header is not a JSON object");
  for (auto it = header.begin(); it != header.end(); ++it) {
    const std::string& name = it.key();
    const std::string where = path_ + ": tensor '" + name + "'";
    if (name == "__metadata__") {
      if (!it->is_object()) VMP_FAIL(path_ + ": __metadata__ is not an object");
      for (auto m = it->begin(); m != it->end(); ++m) {
        if (!m->is_string()) VMP_FAIL(path_ + ": __metadata__ value '" + m.key() + "' is not a string");
        metadata_[m.key()] = m->get<std::string>();
      }
      continue;
    }
    const nlohmann::json& t = *it;
    if (!t.is_object() || !t.contains("dtype") || !t.contains("shape") || !t.contains("data_offsets"))
      VMP_FAIL(where + ": needs dtype, shape and data_offsets");
    TensorInfo info;
    info.name = name;
    if (!t["dtype"].is_string() || !parse_dtype(t["dtype"].get<std::string>(), info.dtype))
      VMP_FAIL(where + ": unknown dtype " + t["dtype"].dump());
    if (!t["shape"].is_array()) VMP_FAIL(where + ": shape is not an array");
    for (const auto& d : t["shape"]) {
      if (!d.is_number_unsigned() && !(d.is_number_integer() && d.get<int64_t>() >= 0))
        VMP_FAIL(where + ": shape entry " + d.dump() + " is not a non-negative integer");
      info.shape.push_back(d.get<uint64_t>());
    }
    const auto& off = t["data_offsets"];
    if (!off.is_array() || off.size() != 2 || !off[0].is_number_unsigned() || !off[1].is_number_unsigned())
      VMP_FAIL(where + ": data_offsets must be two non-negative integers");
    info.begin = off[0].get<uint64_t>();
    info.end = off[1].get<uint64_t>();
    if (info.begin > info.end || info.end > data_size)
      VMP_FAIL(where + ": byte range [" + std::to_string(info.begin) + ", " + std::to_string(info.end) +
               ") lies outside the data section of " + std::to_string(data_size) + " bytes (file truncated?)");
    uint64_t elements = 1;
    for (uint64_t d : info.shape) {
      if (d && elements > (uint64_t(1) << 50) / d) VMP_FAIL(where + ": shape " + shape_text(info.shape) + " is absurdly large");
      elements *= d;
    }
    if (elements * dtype_size(info.dtype) != info.end - info.begin)
      VMP_FAIL(where + ": shape " + shape_text(info.shape) + " of " + dtype_name(info.dtype) + " needs " +
               std::to_string(elements * dtype_size(info.dtype)) + " bytes but its range holds " +
               std::to_string(info.end - info.begin));
    index_[name] = tensors_.size();
    tensors_.push_back(std::move(info));
  }
  std::vector<const TensorInfo*> by_offset;
  for (const auto& t : tensors_) by_offset.push_back(&t);
  std::sort(by_offset.begin(), by_offset.end(), [](auto* a, auto* b) { return a->begin < b->begin; });
  for (size_t i = 1; i < by_offset.size(); ++i)
    if (by_offset[i]->begin < by_offset[i - 1]->end && by_offset[i]->begin != by_offset[i]->end)
      VMP_FAIL(path_ + ": tensors '" + by_offset[i - 1]->name + "' and '" + by_offset[i]->name +
               "' have overlapping byte ranges");
}

bool SafetensorsFile::has(const std::string& name) const { return index_.count(name) != 0; }

const TensorInfo& SafetensorsFile::info(const std::string& name) const {
  auto it = index_.find(name);
  if (it == index_.end()) VMP_FAIL(path_ + ": tensor '" + name + "' is missing");
  return tensors_[it->second];
}

const TensorInfo& SafetensorsFile::expect(const std::string& name, const std::vector<uint64_t>& shape) const {
  const TensorInfo& t = info(name);
  if (t.shape != shape)
    VMP_FAIL(path_ + ": tensor '" + name + "' has shape " + shape_text(t.shape) + ", expected " + shape_text(shape));
  return t;
}

std::vector<float> SafetensorsFile::read_f32(const std::string& name) const {
  const TensorInfo& t = info(name);
  const uint8_t* p = data_ + data_start_ + t.begin;
  std::vector<float> out(t.elements());
  switch (t.dtype) {
    case DType::f32:
      std::memcpy(out.data(), p, out.size() * 4);  // little-endian host, as safetensors is
      break;
    case DType::f16:
    case DType::bf16:
      for (size_t i = 0; i < out.size(); ++i) {
        const uint16_t h = uint16_t(p[2 * i] | p[2 * i + 1] << 8);
        if (t.dtype == DType::f16) {
          out[i] = half_to_float(h);
        } else {
          const uint32_t bits = uint32_t(h) << 16;
          std::memcpy(&out[i], &bits, 4);
        }
      }
      break;
    default:
      VMP_FAIL(path_ + ": tensor '" + name + "' is " + dtype_name(t.dtype) + ", not a floating-point tensor");
  }
  return out;
}

std::vector<int64_t> SafetensorsFile::read_int(const std::string& name) const {
  const TensorInfo& t = info(name);
  const uint8_t* p = data_ + data_start_ + t.begin;
  std::vector<int64_t> out(t.elements());
  for (size_t i = 0; i < out.size(); ++i) {
    switch (t.dtype) {
      case DType::i32: {
        int32_t v;
        std::memcpy(&v, p + 4 * i, 4);
        out[i] = v;
        break;
      }
      case DType::i64: std::memcpy(&out[i], p + 8 * i, 8); break;
      case DType::u8: out[i] = p[i]; break;
      default: VMP_FAIL(path_ + ": tensor '" + name + "' is " + dtype_name(t.dtype) + ", not an integer tensor");
    }
  }
  return out;
}

void write_safetensors(const std::string& path, const std::vector<TensorToWrite>& tensors,
                       const std::map<std::string, std::string>& metadata) {
  nlohmann::json header = nlohmann::json::object();
  if (!metadata.empty()) header["__metadata__"] = metadata;
  uint64_t offset = 0;
  // Each tensor's storage: F32 values, else I64 ints, else F16 halves.
  enum class Kind { f32, i64, f16 };
  auto kind_of = [](const TensorToWrite& t) {
    if (!t.values.empty()) return Kind::f32;
    if (!t.ints.empty()) return Kind::i64;
    return t.halves.empty() ? Kind::f32 : Kind::f16;
  };
  for (const auto& t : tensors) {
    uint64_t n = 1;
    for (uint64_t d : t.shape) n *= d;
    const Kind k = kind_of(t);
    const size_t have = k == Kind::f32 ? t.values.size() : k == Kind::i64 ? t.ints.size() : t.halves.size();
    if (n != have) VMP_FAIL("write_safetensors: tensor '" + t.name + "' shape does not match its values");
    const uint64_t bytes = n * (k == Kind::i64 ? 8 : k == Kind::f16 ? 2 : 4);
    header[t.name] = {{"dtype", k == Kind::i64 ? "I64" : k == Kind::f16 ? "F16" : "F32"},
                      {"shape", t.shape},
                      {"data_offsets", {offset, offset + bytes}}};
    offset += bytes;
  }
  std::string text = header.dump();
  while ((8 + text.size()) % 8) text += ' ';  // keep the data section 8-byte aligned
  const std::string tmp = path + ".partial";
  {
    std::ofstream f(tmp, std::ios::binary);
    if (!f) VMP_FAIL("cannot write " + tmp);
    uint8_t len[8];
    for (int i = 0; i < 8; ++i) len[i] = uint8_t(uint64_t(text.size()) >> (8 * i));
    f.write(reinterpret_cast<const char*>(len), 8);
    f.write(text.data(), static_cast<std::streamsize>(text.size()));
    for (const auto& t : tensors) {
      const Kind k = kind_of(t);
      if (k == Kind::i64)
        f.write(reinterpret_cast<const char*>(t.ints.data()), static_cast<std::streamsize>(t.ints.size() * 8));
      else if (k == Kind::f16)
        f.write(reinterpret_cast<const char*>(t.halves.data()), static_cast<std::streamsize>(t.halves.size() * 2));
      else
        f.write(reinterpret_cast<const char*>(t.values.data()), static_cast<std::streamsize>(t.values.size() * 4));
    }
    if (!f) VMP_FAIL("writing " + tmp + " failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) VMP_FAIL("cannot rename " + tmp + " to " + path);
}

}  // namespace engine
