// SPDX-License-Identifier: MIT
// Output files that are either complete or absent: everything is written to a temporary sibling
// (same folder, same extension, so that format-sniffing writers such as cv::VideoWriter still work)
// and renamed onto the final name only when complete. A temporary file left by an exception is
// removed by the destructor, one left by SIGINT / SIGTERM by remove_pending_files_on_signal().
#pragma once
#include <cstddef>
#include <string>

namespace vmp {

class PendingFile {
 public:
  explicit PendingFile(std::string path);
  ~PendingFile();  // removes the temporary file unless commit() succeeded
  PendingFile(const PendingFile&) = delete;
  PendingFile& operator=(const PendingFile&) = delete;

  const std::string& temp() const { return temp_; }  // write here
  const std::string& path() const { return path_; }
  void commit();  // renames temp() onto path(); throws engine::Error if that fails

 private:
  std::string path_, temp_;
  int slot_ = -1;
  bool committed_ = false;
};

// Writes bytes through a PendingFile.
void write_file_atomically(const std::string& path, const void* data, size_t size);
void write_file_atomically(const std::string& path, const std::string& text);

// Installs SIGINT and SIGTERM handlers that delete every pending temporary file and exit with
// 128 + the signal (for command-line tools; a library user decides their own signal policy).
void remove_pending_files_on_signal();

}  // namespace vmp
