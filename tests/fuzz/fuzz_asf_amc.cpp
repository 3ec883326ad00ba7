// SPDX-License-Identifier: MIT
// libFuzzer target: an ASF skeleton and an AMC motion (vmp/io/asf_amc.h), one input holding both
// (split at the first NUL byte), then Acclaim's forward kinematics of the first and last frame.
#include <sstream>

#include "tests/fuzz/fuzz_entry.h"
#include "vmp/motion/asf_motion.h"

std::string vmp_fuzz_asf_amc(const uint8_t* data, size_t size) {
  return vmp_fuzz::outcome([&] {
    const std::string text(reinterpret_cast<const char*>(data), size);
    const size_t split = text.find('\0');
    std::istringstream asf(text.substr(0, split)), amc(split == std::string::npos ? "" : text.substr(split + 1));
    const vmp::AsfSkeleton skeleton = vmp::parse_asf(asf, "fuzz.asf");
    const vmp::AmcMotion motion = vmp::parse_amc(amc, skeleton, "fuzz.amc");
    const vmp::BvhMotion m = vmp::bvh_from_asf_amc(skeleton, motion, 120);
    m.world_positions(0);
    m.world_positions(m.frames.size() - 1);
  });
}
VMP_FUZZ_TARGET(asf_amc)
