// SPDX-License-Identifier: MIT
// NumPy .npz archives (np.savez and np.savez_compressed: a zip of .npy files), as AMASS motions and
// many body-model files come: each array read as float32 or int64, with its shape; everything is
// checked and errors name the file and the array.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace vmp {

struct NpyArray {
  std::vector<uint64_t> shape;
  std::string dtype;             // numpy's descr, e.g. "<f8", "<i4", "|u1"
  std::vector<double> values;    // every element of a numeric array, converted; row-major (C order)
  std::vector<std::string> text; // every element of a string array ('<U' or '|S'), e.g. AMASS's gender
  uint64_t elements() const;
};

class NpzFile {
 public:
  explicit NpzFile(const std::string& path);
  // An archive already in memory; `what` names it in errors.
  static NpzFile from_bytes(const std::vector<uint8_t>& bytes, const std::string& what);
  bool has(const std::string& name) const { return arrays_.count(name) != 0; }
  const NpyArray& get(const std::string& name) const;  // throws naming the file and the array
  std::vector<float> floats(const std::string& name) const;
  std::vector<int64_t> ints(const std::string& name) const;
  std::vector<std::string> names() const;

 private:
  NpzFile() = default;
  void parse(const std::vector<uint8_t>& z);
  std::string path_;
  std::map<std::string, NpyArray> arrays_;
};

// Parses one .npy image; `what` names it in errors.
NpyArray parse_npy(const uint8_t* data, size_t size, const std::string& what);

// One array to write: float64 values of the given shape, or (when is_text) a 0-d unicode string,
// or (when bytes is set) uint8 values of the given shape (images).
struct NpzArray {
  std::vector<uint64_t> shape;
  std::vector<double> values;
  std::string text;
  bool is_text = false;
  std::vector<uint8_t> bytes;
  bool is_bytes = false;
  static NpzArray string(std::string s) { return {{}, {}, std::move(s), true, {}, false}; }
  static NpzArray uint8(std::vector<uint64_t> shape, std::vector<uint8_t> b) { return {std::move(shape), {}, "", false, std::move(b), true}; }
};

// Writes a stored (uncompressed) .npz, as np.savez does, through a temporary file and a rename.
void write_npz(const std::string& path, const std::map<std::string, NpzArray>& arrays);

}  // namespace vmp
