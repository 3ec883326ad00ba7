// SPDX-License-Identifier: MIT
#include "vmp/capture/batch.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>

#include "engine/error.h"
#include "vmp/capture/video_frames.h"

namespace vmp {
namespace {

namespace fs = std::filesystem;

bool is_video_file(const fs::path& p) {
  static const std::set<std::string> kVideo = {".mp4", ".avi", ".mov", ".mkv", ".webm", ".m4v", ".mpg", ".mpeg"};
  return kVideo.count(lower_extension(p.string())) != 0;
}

std::string trimmed(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

// A decimal count from the environment; -1 when unset, throws when set to something else.
long env_number(const char* name) {
  const char* v = std::getenv(name);
  if (!v || !*v) return -1;
  char* end = nullptr;
  const long n = std::strtol(v, &end, 10);
  if (*end || n < 0) VMP_FAIL(std::string(name) + "='" + v + "' is not a non-negative number");
  return n;
}

}  // namespace

std::vector<std::string> read_manifest(const std::string& manifest) {
  std::error_code ec;
  std::vector<std::string> out;
  if (fs::is_directory(manifest, ec)) {
    for (const auto& e : fs::directory_iterator(manifest, ec))
      if (e.is_regular_file() && is_video_file(e.path())) out.push_back(e.path().string());
    if (ec) VMP_FAIL("cannot list the manifest folder " + manifest + ": " + ec.message());
    std::sort(out.begin(), out.end());
    if (out.empty()) VMP_FAIL("the manifest folder " + manifest + " holds no video file (.mp4 .avi .mov .mkv .webm .m4v .mpg .mpeg)");
    return out;
  }
  std::ifstream in(manifest);
  if (!in) VMP_FAIL("cannot read the manifest " + manifest + " (a file with one video path per line, or a folder of videos)");
  const fs::path base = fs::path(manifest).parent_path();
  std::set<std::string> seen;
  std::string line;
  for (size_t number = 1; std::getline(in, line); ++number) {
    const std::string entry = trimmed(line);
    if (entry.empty() || entry[0] == '#') continue;
    const std::string path = fs::path(entry).is_absolute() || base.empty() ? entry : (base / entry).string();
    if (!seen.insert(path).second)
      VMP_FAIL(manifest + ":" + std::to_string(number) + ": " + entry + " is listed twice (it would be captured twice)");
    out.push_back(path);
  }
  if (out.empty()) VMP_FAIL("the manifest " + manifest + " lists no video");
  return out;
}

Shard parse_shard(const std::string& text) {
  unsigned long i = 0, n = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%lu/%lu%c", &i, &n, &tail) != 2 || n == 0 || i >= n || text.find('-') != std::string::npos)
    VMP_FAIL("--shard '" + text + "': expected I/N with 0 <= I < N, e.g. 0/4 for the first of four workers");
  return {uint32_t(i), uint32_t(n)};
}

Shard shard_from_environment() {
  const long id = env_number("SLURM_ARRAY_TASK_ID");
  if (id < 0) return {};
  const long count = env_number("SLURM_ARRAY_TASK_COUNT");
  const long min = std::max(0L, env_number("SLURM_ARRAY_TASK_MIN"));
  const long max = env_number("SLURM_ARRAY_TASK_MAX");
  if (count <= 0) VMP_FAIL("SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not: pass --shard I/N");
  if (max >= 0 && max - min + 1 != count)
    VMP_FAIL("the Slurm array " + std::to_string(min) + "-" + std::to_string(max) + " has " + std::to_string(count) +
             " tasks, not one per index (a step or a list): use --array=0-" + std::to_string(count - 1) +
             " or pass --shard I/N");
  if (id < min || id - min >= count) VMP_FAIL("SLURM_ARRAY_TASK_ID " + std::to_string(id) + " is outside the array");
  return {uint32_t(id - min), uint32_t(count)};
}

std::vector<size_t> shard_entries(size_t n, const Shard& s) {
  std::vector<size_t> out;
  for (size_t i = s.index; i < n; i += s.count) out.push_back(i);
  return out;
}

std::string output_folder_name(const std::string& entry) {
  std::string stem = fs::path(entry).stem().string();
  for (char& c : stem)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') c = '_';
  if (stem.empty() || stem[0] == '.') stem = "video" + stem;
  uint64_t h = 1469598103934665603ull;  // FNV-1a: the same on every machine and every run
  for (unsigned char c : entry) h = (h ^ c) * 1099511628211ull;
  char hex[9];
  std::snprintf(hex, sizeof hex, "%08x", unsigned((h ^ (h >> 32)) & 0xffffffffu));
  return stem + "-" + hex;
}

const std::vector<std::string>& capture_output_files() {
  static const std::vector<std::string> files = {"motion.npz", "motion.json", "motion.bvh"};
  return files;
}

bool capture_outputs_complete(const std::string& dir, const std::vector<std::string>& optional) {
  std::error_code ec;
  for (const auto* files : {&capture_output_files(), &optional})
    for (const std::string& f : *files)
      if (!fs::is_regular_file(fs::path(dir) / f, ec)) return false;
  return true;
}

}  // namespace vmp
