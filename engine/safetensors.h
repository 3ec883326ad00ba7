// SPDX-License-Identifier: MIT
// safetensors files: an 8-byte little-endian header length, a JSON header
// {"name": {"dtype": "F32", "shape": [..], "data_offsets": [begin, end]}, ..., "__metadata__": {..}},
// then the raw little-endian data. Files are memory-mapped; every field and byte range is checked
// and every error names the file, the tensor and the problem.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace engine {

enum class DType { f32, f16, bf16, i32, i64, u8 };
const char* dtype_name(DType t);
size_t dtype_size(DType t);

struct TensorInfo {
  std::string name;
  DType dtype = DType::f32;
  std::vector<uint64_t> shape;
  uint64_t begin = 0, end = 0;  // byte range inside the data section
  uint64_t elements() const;
};

class SafetensorsFile {
 public:
  explicit SafetensorsFile(const std::string& path);
  // Parses an in-memory image (the fuzz target and tests use this); `label` stands in for the path.
  static SafetensorsFile from_bytes(std::vector<uint8_t> bytes, const std::string& label);
  ~SafetensorsFile();
  SafetensorsFile(SafetensorsFile&& other) noexcept;
  SafetensorsFile& operator=(SafetensorsFile&&) = delete;
  SafetensorsFile(const SafetensorsFile&) = delete;
  SafetensorsFile& operator=(const SafetensorsFile&) = delete;

  const std::string& path() const { return path_; }
  const std::map<std::string, std::string>& metadata() const { return metadata_; }
  const std::vector<TensorInfo>& tensors() const { return tensors_; }
  bool has(const std::string& name) const;
  const TensorInfo& info(const std::string& name) const;  // throws naming the file and the tensor
  // The tensor converted to float32 (F32 as is, F16 and BF16 widened).
  std::vector<float> read_f32(const std::string& name) const;
  // An integer tensor (I32, I64, U8) widened to int64.
  std::vector<int64_t> read_int(const std::string& name) const;
  // Checks the tensor exists with exactly this shape.
  const TensorInfo& expect(const std::string& name, const std::vector<uint64_t>& shape) const;

 private:
  SafetensorsFile() = default;
  void parse();

  std::string path_;
  const uint8_t* data_ = nullptr;  // whole file
  uint64_t size_ = 0;
  uint64_t data_start_ = 0;
  void* mapping_ = nullptr;        // mmap'd region, or null when owned_ holds the bytes
  std::vector<uint8_t> owned_;
  std::vector<TensorInfo> tensors_;
  std::map<std::string, size_t> index_;
  std::map<std::string, std::string> metadata_;
};

struct TensorToWrite {
  std::string name;
  std::vector<uint64_t> shape;
  std::vector<float> values;   // written as F32
  std::vector<int64_t> ints;   // or, when values is empty and ints is not, as I64
  std::vector<uint16_t> halves;  // or, when both are empty, IEEE half bits written as F16 (converted
                                 // fp16 models keep their bytes)
};
// Writes to `path` through a temporary file and a rename: no half-written file on failure.
void write_safetensors(const std::string& path, const std::vector<TensorToWrite>& tensors,
                       const std::map<std::string, std::string>& metadata);

float half_to_float(uint16_t h);

}  // namespace engine
