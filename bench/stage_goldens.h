// SPDX-License-Identifier: MIT
// The stage entries (motion encoder, generator, video encoder, capture) have no CPU reference, so
// each is verified before it is timed against the PyTorch model of record: torch_goldens.py (tests/
// in the source tree, PREFIX/share/vmp/bench when installed) writes a golden of the stage at the
// run's config (random weights, inputs, PyTorch's outputs); the same graph builder runs on the
// golden's weights and inputs, and every output element must agree within 1e-3 (1 + |want|), the
// agreement tests' bound. Without a python3 that imports torch the entry is marked unverified
// (printed, and "verified": false in the JSON), never passed off as checked.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "bench/entries.h"

namespace bench {

class StageGoldens {
 public:
  // `script`: torch_goldens.py; the config ("tiny" or "base") is the session's.
  StageGoldens(Session& session, std::string script);
  ~StageGoldens();  // removes the golden files it made

  // Each sets row.verified, or row.ok = false with a note when an output disagrees, or
  // row.unverified_why when no golden could be made.
  void verify_motion_encoder(Row& row);
  void verify_motion_generator(Row& row);
  void verify_video_encoder(Row& row);

 private:
  // The golden file of `stage` (made once per run), or "" with row.unverified_why set.
  std::string golden(const std::string& stage, Row& row);
  void compare(Row& row, const std::string& what, const std::vector<float>& got, const std::vector<float>& want);

  Session& session_;
  std::string script_, config_, python_;
  bool looked_for_python_ = false;
  std::map<std::string, std::string> files_;
};

}  // namespace bench
