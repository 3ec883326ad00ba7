// SPDX-License-Identifier: MIT
// libFuzzer target: .npz archives and .npy arrays (vmp/io/npz.h), then the AMASS motion
// (vmp/io/amass_npz.h) and SMPL body (vmp/body/body_model.h) checks on whatever parsed. Any input may be
// rejected with engine::Error; a crash, hang or sanitizer report is a bug.
#include <vector>

#include "tests/fuzz/fuzz_entry.h"
#include "vmp/body/body_model.h"
#include "vmp/io/amass_npz.h"
#include "vmp/io/npz.h"

std::string vmp_fuzz_npz(const uint8_t* data, size_t size) {
  std::string archive, motion = "not tried", body = "not tried";
  archive = vmp_fuzz::outcome([&] {
    const vmp::NpzFile f = vmp::NpzFile::from_bytes(std::vector<uint8_t>(data, data + size), "fuzz.npz");
    for (const std::string& name : f.names()) {
      (void)f.get(name).elements();
      f.floats(name);
    }
    motion = vmp_fuzz::outcome([&] { vmp::motion_from_npz(f, "fuzz.npz"); });
    body = vmp_fuzz::outcome([&] { vmp::body_model_from_npz(f, "fuzz.npz"); });
  });
  const std::string array = vmp_fuzz::outcome([&] { vmp::parse_npy(data, size, "fuzz.npy"); });
  return "npz " + archive + " | motion " + motion + " | body " + body + " | npy " + array;
}
VMP_FUZZ_TARGET(npz)
