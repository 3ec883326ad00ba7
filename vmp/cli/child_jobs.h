// SPDX-License-Identifier: MIT
// A command split over child processes of itself. On lavapipe one process with two threads keeps its
// second core half idle on a chain of small dispatches (each layer reads what the other core wrote),
// while two processes of one thread each keep both busy: `vmp synth --jobs 2` renders and tracks
// 1.9x the views a second of one process on a 2-core machine (docs/BLAZEPOSE.md).
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace vmp::cli {

// This process's own command line (argv[0] first), as the kernel holds it.
std::vector<std::string> own_command_line();

struct ChildJobs {
  // Arguments appended to the command line of job i of n (e.g. {"--shard", "i/n", "-q"}).
  std::function<std::vector<std::string>(unsigned i, unsigned n)> extra_args;
  // Called about twice a second while the jobs run (progress from their output files).
  std::function<void()> poll;
};

// Runs `jobs` copies of this command (/proc/self/exe with own_command_line()'s arguments and each
// job's extra ones), their standard output discarded and their errors passed through. Unless the
// environment sets it, each gets LP_NUM_THREADS = the hardware threads / jobs (at least 1). Waits for
// all; if one fails, stops the others and fails with which one and how.
void run_child_jobs(unsigned jobs, const ChildJobs& how);

}  // namespace vmp::cli
