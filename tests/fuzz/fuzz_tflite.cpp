// SPDX-License-Identifier: MIT
// libFuzzer target: TFLite model files (vmp/io/tflite.h), then what the converter makes of whatever
// parsed (vmp/landmarks/tflite_convert.h): every constant read and densified, the graph translated
// and its JSON read back. Any input may be rejected with engine::Error; a crash, hang or sanitizer
// report is a bug.
#include <vector>

#include "tests/fuzz/fuzz_entry.h"
#include "vmp/io/tflite.h"
#include "vmp/landmarks/tflite_convert.h"

std::string vmp_fuzz_tflite(const uint8_t* data, size_t size) {
  std::string convert = "not tried";
  const std::string parse = vmp_fuzz::outcome([&] {
    const vmp::tflite::Model m = vmp::tflite::parse_model(std::vector<uint8_t>(data, data + size), "fuzz.tflite");
    for (size_t i = 0; i < m.tensors.size(); ++i)
      if (m.is_constant(m.tensors[i])) {
        (void)vmp_fuzz::outcome([&] { m.float_values(int32_t(i)); });
        (void)vmp_fuzz::outcome([&] { m.int32_values(int32_t(i)); });
      }
    convert = vmp_fuzz::outcome([&] {
      const vmp::landmarks::ConvertedGraph g = vmp::landmarks::convert_tflite(m);
      vmp::landmarks::parse_graph_json(vmp::landmarks::graph_json(g), "fuzz graph");
    });
  });
  return "tflite " + parse + " | convert " + convert;
}
VMP_FUZZ_TARGET(tflite)
