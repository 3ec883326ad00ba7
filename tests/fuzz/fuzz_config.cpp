// SPDX-License-Identifier: MIT
// libFuzzer target: the model configs a weight file carries (MotionConfig / VideoEncoderConfig
// from_json), and their round trip through to_json.
#include "tests/fuzz/fuzz_entry.h"
#include "vmp/model/motion_vae.h"
#include "vmp/model/video_encoder.h"

std::string vmp_fuzz_config(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string motion = vmp_fuzz::outcome([&] {
    const vmp::MotionConfig c = vmp::MotionConfig::from_json(text);
    vmp::MotionConfig::from_json(c.to_json());
  });
  const std::string video = vmp_fuzz::outcome([&] {
    const vmp::VideoEncoderConfig c = vmp::VideoEncoderConfig::from_json(text);
    vmp::VideoEncoderConfig::from_json(c.to_json());
  });
  return "motion " + motion + " | video " + video;
}
VMP_FUZZ_TARGET(config)
