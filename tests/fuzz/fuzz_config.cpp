// SPDX-License-Identifier: MIT
// libFuzzer target: the model configs a weight file carries (MotionConfig / VideoEncoderConfig
// from_json), and their round trip through to_json.
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/error.h"
#include "vmp/motion.h"
#include "vmp/video.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const vmp::MotionConfig c = vmp::MotionConfig::from_json(text);
    vmp::MotionConfig::from_json(c.to_json());
  } catch (const engine::Error&) {
  }
  try {
    const vmp::VideoEncoderConfig c = vmp::VideoEncoderConfig::from_json(text);
    vmp::VideoEncoderConfig::from_json(c.to_json());
  } catch (const engine::Error&) {
  }
  return 0;
}
