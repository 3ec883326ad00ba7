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

  // Each sets row.verified, or row.ok = false with a note when an output disagrees, or
  // row.unverified_why when no golden could be made. A stage's golden is made and its graph run
  // once per process; every entry that uses the stage is judged against those outputs (through
  // Session::verify, so the --break hook applies per entry).
  void verify_motion_encoder(Row& row);
  void verify_motion_generator(Row& row);
  void verify_video_encoder(Row& row);

 private:
  struct Output {
    std::string what;
    std::vector<float> got, want;
  };
  struct Check {
    std::string unverified_why, failure;  // no golden could be made: no torch / the script failed
    std::vector<Output> outputs;
  };
  using Run = std::vector<Output> (*)(engine::Device&, const std::string& golden);

  // The stage's check, made on first use: the golden from torch_goldens.py, then `run` on it.
  const Check& check(const std::string& stage, Run run);
  void judge(Row& row, const Check& c) const;

  Session& session_;
  std::string script_, config_;
  std::map<std::string, Check> checks_;
};

}  // namespace bench
