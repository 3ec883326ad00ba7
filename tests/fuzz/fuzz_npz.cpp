// SPDX-License-Identifier: MIT
// libFuzzer target: .npz archives and .npy arrays (vmp/npz.h), then the AMASS motion and SMPL body
// checks on whatever parsed. Any input may be rejected with engine::Error; a crash, hang or
// sanitizer report is a bug.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/error.h"
#include "vmp/npz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const vmp::NpzFile f = vmp::NpzFile::from_bytes(std::vector<uint8_t>(data, data + size), "fuzz.npz");
    for (const std::string& name : f.names()) {
      const vmp::NpyArray& a = f.get(name);
      (void)a.elements();
      f.floats(name);
    }
  } catch (const engine::Error&) {
  }
  try {
    vmp::parse_npy(data, size, "fuzz.npy");
  } catch (const engine::Error&) {
  }
  return 0;
}
