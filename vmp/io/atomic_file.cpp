// SPDX-License-Identifier: MIT
#include "vmp/io/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "engine/error.h"

namespace vmp {
namespace {

// The signal handler may only use async-signal-safe calls: the pending names live in fixed slots
// that it reads and unlink()s, claimed and released with atomics.
constexpr int kSlots = 32;
constexpr size_t kNameMax = 4096;
char g_names[kSlots][kNameMax];
std::atomic<bool> g_used[kSlots];

int claim(const std::string& name) {
  if (name.size() >= kNameMax) return -1;
  for (int i = 0; i < kSlots; ++i) {
    bool expected = false;
    if (g_used[i].compare_exchange_strong(expected, true)) {
      std::memcpy(g_names[i], name.c_str(), name.size() + 1);
      return i;
    }
  }
  return -1;  // more than kSlots files at once: still removed on exceptions, not on a signal
}

void release(int slot) {
  if (slot >= 0) g_used[slot].store(false);
}

extern "C" void on_signal(int sig) {
  for (int i = 0; i < kSlots; ++i)
    if (g_used[i].load()) unlink(g_names[i]);
  _exit(128 + sig);
}

}  // namespace

PendingFile::PendingFile(std::string path) : path_(std::move(path)) {
  const size_t slash = path_.find_last_of('/');
  const size_t dot = path_.find_last_of('.');
  const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash + 1);
  const std::string stem = has_ext ? path_.substr(0, dot) : path_, ext = has_ext ? path_.substr(dot) : "";
  temp_ = stem + ".partial-" + std::to_string(getpid()) + ext;
  slot_ = claim(temp_);
}

PendingFile::~PendingFile() {
  if (!committed_) std::remove(temp_.c_str());
  release(slot_);
}

void PendingFile::commit() {
  if (std::rename(temp_.c_str(), path_.c_str()) != 0)
    VMP_FAIL("cannot rename " + temp_ + " to " + path_ + ": " + std::strerror(errno));
  committed_ = true;
}

void write_file_atomically(const std::string& path, const void* data, size_t size) {
  PendingFile out(path);
  {
    std::ofstream f(out.temp(), std::ios::binary);
    if (!f) VMP_FAIL("cannot write " + out.temp() + ": " + std::strerror(errno));
    f.write(static_cast<const char*>(data), std::streamsize(size));
    f.close();
    if (!f) VMP_FAIL("cannot write " + out.temp() + " (disk full?)");
  }
  out.commit();
}

void write_file_atomically(const std::string& path, const std::string& text) {
  write_file_atomically(path, text.data(), text.size());
}

void remove_pending_files_on_signal() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

}  // namespace vmp
