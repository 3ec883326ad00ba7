// SPDX-License-Identifier: MIT
// vmp_bench entries and the session they report to. Every entry verifies its kernel once against the
// CPU reference, then times it (time_work), then emits one Row.
#pragma once
#include <csignal>
#include <memory>
#include <regex>
#include <string>
#include <vector>

#include "bench/ceiling.h"
#include "bench/timing.h"

namespace bench {

class StageGoldens;  // bench/stage_goldens.h

struct Row {
  std::string name;
  std::string group;      // "kernels", "stages", "pipeline"
  Timing timing;
  double work = 0;        // flops, or bytes when memory_bound, per run
  bool memory_bound = false;
  bool ok = true;
  std::string note;       // why it FAILED
  bool verified = false;  // its output agreed with a reference before timing (Session::verify)
  std::string unverified_why;  // when it could not be checked (stage entries without torch: bench/stage_goldens.h)
  double torch_ms = 0;    // the PyTorch CPU peer's median for the same entry at its fastest, 0 if not measured
  std::string torch_mode;  // which of the peer's modes that was (bench/torch_peer.py, MODES)
  double torch_eager_ms = 0;  // the peer in eager NCHW (the peer vmp_bench compared against before), 0 if none
  double tflite_ms = 0;   // BlazePose entries: the original TFLite runtime's median on the same crop, 0 if not run
  double items = 0;       // what one run processes, for a per-second figure ("frames", "crops"); 0: none
  std::string item_unit;

  double rate() const;    // GFLOP/s or GB/s
};

struct Options {
  int repeat = 5;
  std::string filter;           // ECMAScript regex on entry names; empty: all
  std::string config = "base";  // base: the paper's sizes; tiny: small shapes for CI
  std::string break_pattern;    // test-only: corrupt the device result of matching entries before verification
  bool profile = false;         // per-node GPU time tables for graph entries
};

class Session {
 public:
  Session(engine::Device& device, Options options, Ceilings ceilings);
  engine::Device& device() { return device_; }
  int repeat() const { return options_.repeat; }
  bool tiny() const { return options_.config == "tiny"; }
  bool profile() const { return options_.profile; }
  const Ceilings& ceilings() const { return ceilings_; }

  // Whether to run an entry: it matches the filter and Ctrl-C has not been pressed.
  bool wants(const std::string& name) const;
  void section(const std::string& title);
  // Compares the device's output with the reference (|d| <= tol * (1 + |want|)); fills row.ok/note.
  void verify(Row& row, std::vector<float> got, const std::vector<float>& want, float tol) const;
  void emit(Row row);  // prints it and keeps it
  std::vector<Row>& rows() { return rows_; }
  bool any_failed() const;

  // The PyTorch goldens the stage entries are verified by (set by main before the entries run).
  StageGoldens& goldens() { return *goldens_; }
  void set_goldens(std::shared_ptr<StageGoldens> g) { goldens_ = std::move(g); }

  static void install_interrupt_handler();
  static bool interrupted();

 private:
  engine::Device& device_;
  Options options_;
  Ceilings ceilings_;
  std::regex filter_, break_;
  std::vector<Row> rows_;
  std::string pending_section_;
  std::shared_ptr<StageGoldens> goldens_;
};

void print_row(const Row& r, const Ceilings& c);
std::vector<float> random_floats(size_t n, uint32_t seed);

void bench_elementwise(Session& s);
void bench_gemm(Session& s);
void bench_transformer(Session& s);
void bench_conv(Session& s);
void bench_mobile(Session& s);  // BlazePose's depthwise and 1x1 layers
void bench_hrnet(Session& s);
void bench_smpl(Session& s);
void bench_motion(Session& s);
void bench_video(Session& s);
void bench_blazepose(Session& s);
void bench_pipeline(Session& s);
void live_capture_entries(Session& s);  // bench_live.cpp, with the capture entries

}  // namespace bench
