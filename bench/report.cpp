// SPDX-License-Identifier: MIT
#include <cmath>
#include <cstdio>
#include <random>

#include "bench/entries.h"

namespace bench {
namespace {
volatile std::sig_atomic_t g_interrupted = 0;
void on_sigint(int) { g_interrupted = 1; }
}  // namespace

double Row::rate() const {
  const double ms = timing.best_estimate_ms();
  return ms > 0 ? work / (ms * 1e6) : 0;
}

Session::Session(engine::Device& device, Options options, Ceilings ceilings)
    : device_(device), options_(std::move(options)), ceilings_(std::move(ceilings)) {
  if (!options_.filter.empty()) filter_ = std::regex(options_.filter);
  if (!options_.break_pattern.empty()) break_ = std::regex(options_.break_pattern);
}

bool Session::wants(const std::string& name) const {
  if (interrupted()) return false;
  return options_.filter.empty() || std::regex_search(name, filter_);
}

// Printed with the section's first row, so a filter that skips a whole section prints nothing of it.
void Session::section(const std::string& title) { pending_section_ = title; }

void Session::verify(Row& row, std::vector<float> got, const std::vector<float>& want, float tol) const {
  if (!options_.break_pattern.empty() && std::regex_search(row.name, break_) && !got.empty())
    got[got.size() / 2] += 1.f;  // the test-only hook: a kernel that gets one element wrong
  row.ok = got.size() == want.size();
  if (!row.ok) row.note = "output size differs from the reference";
  for (size_t i = 0; row.ok && i < got.size(); ++i)
    if (!(std::fabs(got[i] - want[i]) <= tol * (1.f + std::fabs(want[i])))) {
      row.ok = false;
      row.note = "element " + std::to_string(i) + " is " + std::to_string(got[i]) + ", reference " +
                 std::to_string(want[i]);
    }
  row.verified = row.ok;
}

void Session::emit(Row row) {
  if (!pending_section_.empty()) std::printf("\n%s\n", pending_section_.c_str());
  pending_section_.clear();
  print_row(row, ceilings_);
  std::fflush(stdout);
  rows_.push_back(std::move(row));
}

bool Session::any_failed() const {
  for (const Row& r : rows_)
    if (!r.ok) return true;
  return false;
}

void Session::install_interrupt_handler() { std::signal(SIGINT, on_sigint); }
bool Session::interrupted() { return g_interrupted != 0; }

void print_row(const Row& r, const Ceilings& c) {
  if (!r.ok) {
    std::printf("  %-48s FAILED: %s\n", r.name.c_str(), r.note.c_str());
    return;
  }
  const double ms = r.timing.best_estimate_ms();
  if (r.memory_bound)
    std::printf("  %-48s %9.3f ms %9.2f GB/s     %5.2fx shader copy (%.2f GB/s)\n", r.name.c_str(), ms, r.rate(),
                r.rate() / c.shader_copy_gbps, c.shader_copy_gbps);
  else
    std::printf("  %-48s %9.3f ms %9.2f GFLOP/s  %5.2fx arithmetic (%.1f GFLOP/s)\n", r.name.c_str(), ms, r.rate(),
                r.rate() / c.gflops, c.gflops);
  std::printf("  %-48s   gpu %s | wall %s%s\n", "", r.timing.has_gpu ? format_ms(r.timing.gpu_ms).c_str() : "n/a",
              format_ms(r.timing.wall_ms).c_str(),
              r.verified ? "" : (" | UNVERIFIED: " + (r.unverified_why.empty() ? std::string("no reference check") : r.unverified_why)).c_str());
}

std::vector<float> random_floats(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> dist(-1.f, 1.f);
  std::vector<float> v(n);
  for (float& x : v) x = dist(rng);
  return v;
}

}  // namespace bench
