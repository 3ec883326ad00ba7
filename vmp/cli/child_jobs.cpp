// SPDX-License-Identifier: MIT
#include "vmp/cli/child_jobs.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <thread>

#include "engine/error.h"

namespace vmp::cli {

std::vector<std::string> own_command_line() {
  std::ifstream f("/proc/self/cmdline", std::ios::binary);
  const std::string all((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::vector<std::string> args;
  size_t at = 0;
  while (at < all.size()) {
    const size_t end = all.find('\0', at);
    args.push_back(all.substr(at, end == std::string::npos ? std::string::npos : end - at));
    if (end == std::string::npos) break;
    at = end + 1;
  }
  if (args.empty()) VMP_FAIL("cannot read this process's command line from /proc/self/cmdline");
  return args;
}

namespace {

pid_t start_job(const std::vector<std::string>& args, unsigned threads) {
  std::vector<std::string> copy = args;
  std::vector<char*> argv;
  for (std::string& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(stdout), std::fflush(stderr);
  const pid_t pid = fork();
  if (pid != 0) return pid;  // the parent, or -1
  if (!std::getenv("LP_NUM_THREADS")) setenv("LP_NUM_THREADS", std::to_string(threads).c_str(), 1);
  const int null = open("/dev/null", O_WRONLY);
  if (null >= 0) dup2(null, STDOUT_FILENO);
  execv("/proc/self/exe", argv.data());
  _exit(127);
}

std::string how_it_ended(int status) {
  if (WIFEXITED(status)) return "exit status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return "signal " + std::to_string(WTERMSIG(status));
  return "status " + std::to_string(status);
}

}  // namespace

void run_child_jobs(unsigned jobs, const ChildJobs& how) {
  const std::vector<std::string> base = own_command_line();
  const unsigned threads = std::max(1u, std::thread::hardware_concurrency() / std::max(1u, jobs));
  struct Job {
    pid_t pid;
    unsigned index;
  };
  std::vector<Job> running;
  auto stop_all = [&] {
    for (const Job& j : running) kill(j.pid, SIGTERM);
    for (const Job& j : running) {
      int status = 0;
      while (waitpid(j.pid, &status, 0) < 0 && errno == EINTR) {
      }
    }
    running.clear();
  };
  for (unsigned i = 0; i < jobs; ++i) {
    std::vector<std::string> args = base;
    const std::vector<std::string> extra = how.extra_args(i, jobs);
    args.insert(args.end(), extra.begin(), extra.end());
    const pid_t pid = start_job(args, threads);
    if (pid < 0) {
      stop_all();
      VMP_FAIL("cannot start job " + std::to_string(i + 1) + " of " + std::to_string(jobs) + " (fork failed)");
    }
    running.push_back({pid, i});
  }
  while (!running.empty()) {
    int status = 0;
    const pid_t done = waitpid(-1, &status, WNOHANG);
    if (done > 0) {
      const auto at = std::find_if(running.begin(), running.end(), [&](const Job& j) { return j.pid == done; });
      if (at == running.end()) continue;
      const unsigned job = at->index;
      running.erase(at);
      if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        stop_all();
        VMP_FAIL("job " + std::to_string(job + 1) + " of " + std::to_string(jobs) + " failed (" + how_it_ended(status) +
                 "; its error is above)");
      }
      continue;
    }
    if (how.poll) how.poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  if (how.poll) how.poll();
}

}  // namespace vmp::cli
