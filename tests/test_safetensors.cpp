// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <algorithm>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>

#include "engine/error.h"
#include "engine/safetensors.h"

namespace {

std::vector<uint8_t> image(const std::string& header, const std::vector<uint8_t>& data, int64_t len_override = -1) {
  std::vector<uint8_t> b(8);
  const uint64_t len = len_override >= 0 ? uint64_t(len_override) : header.size();
  for (int i = 0; i < 8; ++i) b[i] = uint8_t(len >> (8 * i));
  b.insert(b.end(), header.begin(), header.end());
  b.insert(b.end(), data.begin(), data.end());
  return b;
}

std::string error_of(const std::vector<uint8_t>& bytes) {
  try {
    engine::SafetensorsFile::from_bytes(bytes, "model.safetensors");
  } catch (const engine::Error& e) {
    return e.what();
  }
  return "";
}

void expect_error(const std::vector<uint8_t>& bytes, const std::string& part) {
  const std::string e = error_of(bytes);
  EXPECT_NE(e.find("model.safetensors"), std::string::npos) << "names the file: " << e;
  EXPECT_NE(e.find(part), std::string::npos) << "expected '" << part << "' in: " << e;
}

std::vector<uint8_t> floats(std::initializer_list<float> v) {
  std::vector<uint8_t> b(v.size() * 4);
  std::memcpy(b.data(), v.begin(), b.size());
  return b;
}

TEST(Safetensors, ReadsF32F16AndMetadata) {
  const uint16_t halfs[2] = {0x3C00, 0xC000};  // 1.0, -2.0
  std::vector<uint8_t> data = floats({1.f, 2.f, 3.f, 4.f, 5.f, 6.f});
  data.insert(data.end(), reinterpret_cast<const uint8_t*>(halfs), reinterpret_cast<const uint8_t*>(halfs) + 4);
  const std::string h = R"({"__metadata__":{"config":"{\"d_model\":256}"},)"
                        R"("w":{"dtype":"F32","shape":[2,3],"data_offsets":[0,24]},)"
                        R"("h":{"dtype":"F16","shape":[2],"data_offsets":[24,28]}})";
  auto f = engine::SafetensorsFile::from_bytes(image(h, data), "model.safetensors");
  EXPECT_EQ(f.metadata().at("config"), "{\"d_model\":256}");
  EXPECT_EQ(f.read_f32("w"), (std::vector<float>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(f.read_f32("h"), (std::vector<float>{1.f, -2.f}));
  EXPECT_NO_THROW(f.expect("w", {2, 3}));
}

TEST(Safetensors, EveryMalformedCaseHasItsClearError) {
  const auto data = floats({1, 2, 3, 4});
  const std::string ok = R"({"w":{"dtype":"F32","shape":[4],"data_offsets":[0,16]}})";
  expect_error({1, 2, 3}, "truncated");
  expect_error(image(ok, data, 1 << 20), "header length");
  expect_error(image("{not json", data), "not valid JSON");
  expect_error(image("[1,2]", data), "not a JSON object");
  expect_error(image(R"({"w":{"dtype":"Q4","shape":[4],"data_offsets":[0,16]}})", data), "unknown dtype");
  expect_error(image(R"({"w":{"dtype":"F32","shape":[5],"data_offsets":[0,16]}})", data), "needs 20 bytes");
  expect_error(image(R"({"w":{"dtype":"F32","shape":[8],"data_offsets":[0,32]}})", data), "outside the data section");
  expect_error(image(R"({"w":{"dtype":"F32","shape":[4],"data_offsets":[16,0]}})", data), "outside the data section");
  expect_error(image(R"({"a":{"dtype":"F32","shape":[3],"data_offsets":[0,12]},)"
                     R"("b":{"dtype":"F32","shape":[2],"data_offsets":[8,16]}})",
                     data),
               "overlapping");
  expect_error(image(R"({"w":{"dtype":"F32","shape":[-4],"data_offsets":[0,16]}})", data), "non-negative");
  expect_error(image(R"({"w":{"dtype":"F32","data_offsets":[0,16]}})", data), "needs dtype, shape and data_offsets");
  expect_error(image(R"({"__metadata__":{"x":1},"w":{"dtype":"F32","shape":[4],"data_offsets":[0,16]}})", data),
               "not a string");
  // A tensor the graph needs that is missing, and a shape that does not match.
  auto f = engine::SafetensorsFile::from_bytes(image(ok, data), "model.safetensors");
  EXPECT_NE(std::string(error_of({})).find("truncated"), std::string::npos);
  try {
    f.info("encoder.layers.0.w");
    ADD_FAILURE() << "missing tensor not reported";
  } catch (const engine::Error& e) {
    EXPECT_NE(std::string(e.what()).find("'encoder.layers.0.w' is missing"), std::string::npos) << e.what();
  }
  try {
    f.expect("w", {2, 2});
    ADD_FAILURE() << "shape mismatch not reported";
  } catch (const engine::Error& e) {
    EXPECT_NE(std::string(e.what()).find("has shape [4], expected [2, 2]"), std::string::npos) << e.what();
  }
}

TEST(Safetensors, WriteThenReadThroughAFile) {
  const std::string path = testing::TempDir() + "/vmp_roundtrip.safetensors";
  engine::write_safetensors(path, {{"a.weight", {2, 2}, {1, 2, 3, 4}}, {"b", {3}, {5, 6, 7}}}, {{"config", "{}"}});
  engine::SafetensorsFile f(path);
  EXPECT_EQ(f.read_f32("a.weight"), (std::vector<float>{1, 2, 3, 4}));
  EXPECT_EQ(f.read_f32("b"), (std::vector<float>{5, 6, 7}));
  EXPECT_EQ(f.metadata().at("config"), "{}");
  std::remove(path.c_str());
  try {
    engine::SafetensorsFile missing(path);
    ADD_FAILURE();
  } catch (const engine::Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

// A short deterministic fuzz run over mutations of a valid file: the parser may throw engine::Error,
// never crash or read out of bounds (run under ASan/valgrind for the memory part; the libFuzzer
// target tests/fuzz/fuzz_safetensors.cpp explores further, see docs/DEVELOPMENT.md).
TEST(Safetensors, MutatedHeadersNeverCrash) {
  const auto data = floats({1, 2, 3, 4, 5, 6, 7, 8});
  const std::string ok = R"({"__metadata__":{"k":"v"},"a":{"dtype":"F32","shape":[2,2],"data_offsets":[0,16]},)"
                         R"("b":{"dtype":"F16","shape":[8],"data_offsets":[16,32]}})";
  const auto base = image(ok, data);
  const size_t data_start = base.size() - data.size();  // 8-byte length + header, then the data bytes
  std::mt19937 rng(99);
  int parsed = 0, rejected = 0, data_only = 0;
  for (int i = 0; i < 3000; ++i) {
    auto m = base;
    const int edits = 1 + rng() % 4;
    for (int e = 0; e < edits; ++e) {
      const size_t at = rng() % m.size();
      switch (rng() % 3) {
        case 0: m[at] = uint8_t(rng()); break;
        case 1: m.erase(m.begin() + at); break;
        default: m.insert(m.begin() + at, uint8_t(rng())); break;
      }
      if (m.empty()) m.push_back(0);
    }
    // Only data bytes changed (same size, same length field and header): the file must still parse,
    // to the same tensors.
    const bool only_data = m.size() == base.size() && std::equal(base.begin(), base.begin() + data_start, m.begin());
    data_only += only_data;
    try {
      auto f = engine::SafetensorsFile::from_bytes(m, "fuzz");
      for (const auto& t : f.tensors()) {
        uint64_t elements = 1;
        for (uint64_t d : t.shape) elements *= d;
        if (t.dtype == engine::DType::f32 || t.dtype == engine::DType::f16) {
          EXPECT_EQ(f.read_f32(t.name).size(), elements) << "mutation " << i << ", tensor " << t.name;
        }
      }
      if (only_data) {
        EXPECT_EQ(f.tensors().size(), 2u) << "mutation " << i;
        EXPECT_EQ(f.info("a").shape, (std::vector<uint64_t>{2, 2})) << "mutation " << i;
        EXPECT_EQ(f.info("b").shape, (std::vector<uint64_t>{8})) << "mutation " << i;
      }
      ++parsed;
    } catch (const engine::Error& e) {
      EXPECT_FALSE(only_data) << "mutation " << i << " changed only data bytes, yet: " << e.what();
      ++rejected;
    }
  }
  // Both outcomes happen, and the seed reaches the data-only case the checks above are about.
  EXPECT_GT(rejected, 0);
  EXPECT_GT(parsed, 0);
  EXPECT_GT(data_only, 0);
}

}  // namespace
