// SPDX-License-Identifier: MIT
#include "vmp/io/npz.h"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

#include "engine/error.h"
#include "vmp/io/atomic_file.h"

namespace vmp {
namespace {

uint32_t le32(const uint8_t* p) { return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24; }
uint16_t le16(const uint8_t* p) { return uint16_t(p[0] | p[1] << 8); }

std::vector<uint8_t> inflate_raw(const uint8_t* src, size_t n, size_t out_size, const std::string& what) {
  // Deflate expands at most 1032:1; a header claiming more is corrupt (and must not size a buffer).
  if (out_size / 1032 > n + 1024) VMP_FAIL(what + ": corrupt zip entry (claims " + std::to_string(out_size) + " bytes from " + std::to_string(n) + ")");
  std::vector<uint8_t> out(out_size);
  z_stream z{};
  if (inflateInit2(&z, -MAX_WBITS) != Z_OK) VMP_FAIL(what + ": cannot start inflating");
  z.next_in = const_cast<Bytef*>(src);
  z.avail_in = static_cast<uInt>(n);
  z.next_out = out.data();
  z.avail_out = static_cast<uInt>(out.size());
  const int r = inflate(&z, Z_FINISH);
  inflateEnd(&z);
  if (r != Z_STREAM_END || z.total_out != out_size) VMP_FAIL(what + ": corrupt compressed data");
  return out;
}

// A zip entry's name as an error message can show it: bytes outside printable ASCII (a NUL would end
// the message) as \xNN.
std::string printable(const std::string& name) {
  std::string out;
  for (unsigned char c : name) {
    if (c >= 32 && c < 127) {
      out += char(c);
    } else {
      char buf[5];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    }
  }
  return out;
}

}  // namespace

uint64_t NpyArray::elements() const {
  uint64_t n = 1;
  for (uint64_t d : shape) n *= d;
  return n;
}

NpyArray parse_npy(const uint8_t* d, size_t size, const std::string& what) {
  if (size < 10 || std::memcmp(d, "\x93NUMPY", 6) != 0) VMP_FAIL(what + ": not a .npy array");
  const uint8_t major = d[6];
  size_t header_len, start;
  if (major == 1) {
    header_len = le16(d + 8);
    start = 10;
  } else {
    if (size < 12) VMP_FAIL(what + ": truncated .npy header");
    header_len = le32(d + 8);
    start = 12;
  }
  if (start + header_len > size) VMP_FAIL(what + ": .npy header runs past the end");
  const std::string h(reinterpret_cast<const char*>(d + start), header_len);
  auto field = [&](const std::string& key) {
    const size_t k = h.find("'" + key + "'");
    if (k == std::string::npos) VMP_FAIL(what + ": .npy header has no " + key);
    return h.substr(h.find(':', k) + 1);
  };
  NpyArray a;
  std::string descr = field("descr");
  descr = descr.substr(descr.find('\'') + 1);
  a.dtype = descr.substr(0, descr.find('\''));
  if (field("fortran_order").find("True") < field("fortran_order").find(','))
    VMP_FAIL(what + ": Fortran-ordered arrays are not supported");
  std::string shape = field("shape");
  shape = shape.substr(shape.find('(') + 1, shape.find(')') - shape.find('(') - 1);
  for (size_t p = 0; p < shape.size();) {
    while (p < shape.size() && (shape[p] == ' ' || shape[p] == ',')) ++p;
    if (p >= shape.size()) break;
    size_t q = p;
    while (q < shape.size() && std::isdigit(static_cast<unsigned char>(shape[q]))) ++q;
    if (q == p) VMP_FAIL(what + ": bad shape in .npy header");
    if (q - p > 12) VMP_FAIL(what + ": a shape entry is too large");
    a.shape.push_back(std::stoull(shape.substr(p, q - p)));
    p = q;
  }
  if (a.dtype.size() < 3 || (a.dtype[0] != '<' && a.dtype[0] != '|' && a.dtype[0] != '='))
    VMP_FAIL(what + ": dtype " + a.dtype + " is not little-endian");
  const char kind = a.dtype[1];
  const std::string digits = a.dtype.substr(2);
  if (digits.empty() || digits.size() > 4 || digits.find_first_not_of("0123456789") != std::string::npos)
    VMP_FAIL(what + ": unsupported dtype " + a.dtype);
  const size_t width = std::stoul(digits);
  if (width == 0) VMP_FAIL(what + ": unsupported dtype " + a.dtype);
  const uint64_t available = size - start - header_len;
  uint64_t n = 1;  // elements, checked against the bytes there are before anything is sized by it
  for (uint64_t dim : a.shape) {
    if (dim != 0 && n > available / dim) n = available + 1;
    else n *= dim;
  }
  const uint8_t* p = d + start + header_len;
  if (n > available / width || n * width > available)
    VMP_FAIL(what + ": the shape needs more bytes than the file holds");
  if (kind == 'U' || kind == 'S') {  // fixed-width strings: UTF-32 code units or bytes, NUL-padded
    const size_t unit = kind == 'U' ? 4 : 1;
    if (n * width * unit > size - start - header_len)
      VMP_FAIL(what + ": shape needs " + std::to_string(n * width * unit) + " bytes, the file holds fewer");
    for (uint64_t i = 0; i < n; ++i) {
      std::string s;
      for (size_t c = 0; c < width; ++c, p += unit) {
        uint32_t code = 0;
        std::memcpy(&code, p, unit);
        if (code == 0) continue;
        s += code < 128 ? char(code) : '?';  // the names vmp reads (gender) are ASCII
      }
      a.text.push_back(s);
    }
    return a;
  }
  const bool integer = (kind == 'i' || kind == 'u') && (width == 1 || width == 2 || width == 4 || width == 8);
  if (!integer && !(kind == 'b' && width == 1) && !(kind == 'f' && (width == 4 || width == 8)))
    VMP_FAIL(what + ": unsupported dtype " + a.dtype);
  a.values.resize(n);
  for (uint64_t i = 0; i < n; ++i, p += width) {
    if (kind == 'f' && width == 4) {
      float v;
      std::memcpy(&v, p, 4);
      a.values[i] = v;
    } else if (kind == 'f' && width == 8) {
      std::memcpy(&a.values[i], p, 8);
    } else if (kind == 'i' || kind == 'u' || kind == 'b') {
      uint64_t raw = 0;
      std::memcpy(&raw, p, width);
      if (kind == 'i' && width < 8 && (raw >> (8 * width - 1)) & 1) raw |= ~uint64_t(0) << (8 * width);  // sign-extend
      a.values[i] = kind == 'i' ? double(int64_t(raw)) : double(raw);
    } else {
      VMP_FAIL(what + ": unsupported dtype " + a.dtype);
    }
  }
  return a;
}

NpzFile::NpzFile(const std::string& path) : path_(path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) VMP_FAIL(path + ": cannot open");
  parse(std::vector<uint8_t>((std::istreambuf_iterator<char>(f)), {}));
}

NpzFile NpzFile::from_bytes(const std::vector<uint8_t>& bytes, const std::string& what) {
  NpzFile f;
  f.path_ = what;
  f.parse(bytes);
  return f;
}

void NpzFile::parse(const std::vector<uint8_t>& z) {
  const std::string& path = path_;
  // Walk the local file headers (np.savez writes them back to back, sizes known up front).
  size_t at = 0;
  while (at + 30 <= z.size() && le32(&z[at]) == 0x04034b50) {
    const uint16_t flags = le16(&z[at + 6]), method = le16(&z[at + 8]);
    uint64_t csize = le32(&z[at + 18]), usize = le32(&z[at + 22]);
    const uint16_t name_len = le16(&z[at + 26]), extra_len = le16(&z[at + 28]);
    if (at + 30 + name_len + extra_len > z.size()) VMP_FAIL(path + ": truncated zip header");
    std::string name(reinterpret_cast<const char*>(&z[at + 30]), name_len);
    const std::string shown = printable(name);
    // Zip64 sizes (numpy writes them for large arrays) live in the extra field.
    for (size_t e = at + 30 + name_len; e + 4 <= at + 30 + name_len + extra_len;) {
      const uint16_t id = le16(&z[e]), len = le16(&z[e + 2]);
      if (e + 4 + len > at + 30 + name_len + extra_len) VMP_FAIL(path + ": " + shown + ": corrupt zip extra field");
      if (id == 0x0001 && len >= 16) {
        std::memcpy(&usize, &z[e + 4], 8);
        std::memcpy(&csize, &z[e + 12], 8);
      }
      e += 4 + len;
    }
    if (flags & 0x08) VMP_FAIL(path + ": " + shown + ": streamed zip entries are not supported");
    const size_t data = at + 30 + name_len + extra_len;
    if (csize > z.size() - data) VMP_FAIL(path + ": " + shown + ": truncated");
    const std::string what = path + ": array '" + (shown.size() > 4 ? shown.substr(0, shown.size() - 4) : shown) + "'";
    std::vector<uint8_t> raw;
    if (method == 0) {
      raw.assign(z.begin() + data, z.begin() + data + csize);
    } else if (method == 8) {
      raw = inflate_raw(&z[data], csize, usize, what);
    } else {
      VMP_FAIL(what + ": unsupported zip compression method " + std::to_string(method));
    }
    if (name.size() > 4 && name.compare(name.size() - 4, 4, ".npy") == 0) name = name.substr(0, name.size() - 4);
    arrays_[name] = parse_npy(raw.data(), raw.size(), what);
    at = data + csize;
  }
  if (arrays_.empty()) VMP_FAIL(path + ": not an .npz archive (no arrays found)");
}

const NpyArray& NpzFile::get(const std::string& name) const {
  auto it = arrays_.find(name);
  if (it == arrays_.end()) VMP_FAIL(path_ + ": array '" + name + "' is missing");
  return it->second;
}

std::vector<float> NpzFile::floats(const std::string& name) const {
  const auto& a = get(name);
  return std::vector<float>(a.values.begin(), a.values.end());
}

std::vector<int64_t> NpzFile::ints(const std::string& name) const {
  const auto& a = get(name);
  std::vector<int64_t> out;
  for (double v : a.values) out.push_back(static_cast<int64_t>(v));
  return out;
}

std::vector<std::string> NpzFile::names() const {
  std::vector<std::string> n;
  for (const auto& kv : arrays_) n.push_back(kv.first);
  return n;
}

void write_npz(const std::string& path, const std::map<std::string, NpzArray>& arrays) {
  std::vector<uint8_t> out, central;
  auto put16 = [](std::vector<uint8_t>& v, uint16_t x) { v.push_back(uint8_t(x)), v.push_back(uint8_t(x >> 8)); };
  auto put32 = [&](std::vector<uint8_t>& v, uint32_t x) { put16(v, uint16_t(x)), put16(v, uint16_t(x >> 16)); };
  uint16_t count = 0;
  for (const auto& kv : arrays) {
    const NpzArray& arr = kv.second;
    std::string shape = "(";
    for (uint64_t d : arr.shape) shape += std::to_string(d) + ",";
    if (arr.shape.size() > 1) shape.pop_back();
    shape += ")";
    const size_t chars = std::max<size_t>(1, arr.text.size());
    const std::string descr = arr.is_text ? "<U" + std::to_string(chars) : arr.is_bytes ? "|u1" : "<f8";
    std::string header = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + (arr.is_text ? "()" : shape) + ", }";
    while ((10 + header.size() + 1) % 64) header += ' ';
    header += '\n';
    std::vector<uint8_t> npy = {0x93, 'N', 'U', 'M', 'P', 'Y', 1, 0};
    put16(npy, uint16_t(header.size()));
    npy.insert(npy.end(), header.begin(), header.end());
    uint64_t elements = 1;
    for (uint64_t d : arr.shape) elements *= d;
    if (arr.is_text) {
      for (size_t c = 0; c < chars; ++c) put32(npy, c < arr.text.size() ? uint8_t(arr.text[c]) : 0);
    } else if (arr.is_bytes) {
      if (elements != arr.bytes.size()) VMP_FAIL("write_npz: array '" + kv.first + "' has " + std::to_string(arr.bytes.size()) +
                                              " bytes for a shape of " + std::to_string(elements));
      npy.insert(npy.end(), arr.bytes.begin(), arr.bytes.end());
    } else {
      if (elements != arr.values.size()) VMP_FAIL("write_npz: array '" + kv.first + "' has " + std::to_string(arr.values.size()) +
                                               " values for a shape of " + std::to_string(elements));
      const auto* b = reinterpret_cast<const uint8_t*>(arr.values.data());
      npy.insert(npy.end(), b, b + arr.values.size() * 8);
    }
    const std::string name = kv.first + ".npy";
    const uint32_t crc = uint32_t(crc32(0, npy.data(), uInt(npy.size()))), offset = uint32_t(out.size());
    put32(out, 0x04034b50), put16(out, 20), put16(out, 0), put16(out, 0), put32(out, 0), put32(out, crc);
    put32(out, uint32_t(npy.size())), put32(out, uint32_t(npy.size())), put16(out, uint16_t(name.size())), put16(out, 0);
    out.insert(out.end(), name.begin(), name.end());
    out.insert(out.end(), npy.begin(), npy.end());
    put32(central, 0x02014b50), put16(central, 20), put16(central, 20), put16(central, 0), put16(central, 0);
    put32(central, 0), put32(central, crc), put32(central, uint32_t(npy.size())), put32(central, uint32_t(npy.size()));
    put16(central, uint16_t(name.size())), put16(central, 0), put16(central, 0), put16(central, 0), put16(central, 0);
    put32(central, 0), put32(central, offset);
    central.insert(central.end(), name.begin(), name.end());
    ++count;
  }
  const uint32_t cd_offset = uint32_t(out.size()), cd_size = uint32_t(central.size());
  out.insert(out.end(), central.begin(), central.end());
  put32(out, 0x06054b50), put16(out, 0), put16(out, 0), put16(out, count), put16(out, count);
  put32(out, cd_size), put32(out, cd_offset), put16(out, 0);
  write_file_atomically(path, out.data(), out.size());
}

}  // namespace vmp
