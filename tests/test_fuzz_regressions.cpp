// SPDX-License-Identifier: MIT
// Replays every fuzz target's kept inputs (tests/fuzz/regressions/<target>/) through the target's
// own entry point (tests/fuzz/fuzz_<target>.cpp, built here without libFuzzer) and checks each ends
// as it did when it was kept: tests/fuzz/regressions/<target>/expected.txt holds one line per input,
// "<file name> <TAB> <outcome>" (parsed, or rejected with its message). An input without a line, or a
// line without an input, fails. After keeping a new input, write its line with
//   VMP_FUZZ_REPLAY_WRITE=1 ./build/tests/test_fuzz_regressions
// and read the diff: the outcome written is what the parser does now.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#ifndef VMP_SOURCE_DIR
#define VMP_SOURCE_DIR "."
#endif

std::string vmp_fuzz_safetensors(const uint8_t* data, size_t size);
std::string vmp_fuzz_npz(const uint8_t* data, size_t size);
std::string vmp_fuzz_bvh(const uint8_t* data, size_t size);
std::string vmp_fuzz_boxes(const uint8_t* data, size_t size);
std::string vmp_fuzz_config(const uint8_t* data, size_t size);
std::string vmp_fuzz_asf_amc(const uint8_t* data, size_t size);
std::string vmp_fuzz_rig_map(const uint8_t* data, size_t size);
std::string vmp_fuzz_tflite(const uint8_t* data, size_t size);

namespace {

namespace fs = std::filesystem;
using Entry = std::string (*)(const uint8_t*, size_t);

// The same targets as tests/fuzz/run_fuzzers.sh.
const std::map<std::string, Entry>& targets() {
  static const std::map<std::string, Entry> t = {{"safetensors", vmp_fuzz_safetensors},
                                                 {"npz", vmp_fuzz_npz},
                                                 {"bvh", vmp_fuzz_bvh},
                                                 {"boxes", vmp_fuzz_boxes},
                                                 {"config", vmp_fuzz_config},
                                                 {"asf_amc", vmp_fuzz_asf_amc},
                                                 {"rig_map", vmp_fuzz_rig_map},
                                                 {"tflite", vmp_fuzz_tflite}};
  return t;
}

fs::path regressions() { return fs::path(VMP_SOURCE_DIR) / "tests" / "fuzz" / "regressions"; }

std::map<std::string, std::string> read_expected(const fs::path& file) {
  std::map<std::string, std::string> m;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    const size_t tab = line.find('\t');
    if (tab == std::string::npos) {
      ADD_FAILURE() << file << ": a line without a tab: " << line;
      continue;
    }
    m[line.substr(0, tab)] = line.substr(tab + 1);
  }
  return m;
}

// One line per outcome: newlines in messages would break the file's format.
std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\t' || c == '\r') c = ' ';
  return s;
}

TEST(FuzzRegressions, EveryTargetHasItsFolder) {
  for (const auto& [name, entry] : targets())
    EXPECT_TRUE(fs::is_regular_file(regressions() / name / "expected.txt")) << name << " has no expected.txt";
  for (const auto& e : fs::directory_iterator(regressions()))
    EXPECT_TRUE(targets().count(e.path().filename().string())) << e.path() << " is no fuzz target's folder";
}

TEST(FuzzRegressions, KeptInputsEndAsTheyDidWhenKept) {
  const bool write = std::getenv("VMP_FUZZ_REPLAY_WRITE") != nullptr;
  size_t replayed = 0;
  for (const auto& [name, entry] : targets()) {
    const fs::path dir = regressions() / name;
    const auto expected = read_expected(dir / "expected.txt");
    std::map<std::string, std::string> now;
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string file = e.path().filename().string();
      if (file == "expected.txt") continue;
      std::ifstream f(e.path(), std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(f)), {});
      now[file] = one_line(entry(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()));
      ++replayed;
      if (write) continue;
      const auto it = expected.find(file);
      if (it == expected.end()) {
        ADD_FAILURE() << name << "/" << file << " has no line in expected.txt; now: " << now[file];
        continue;
      }
      EXPECT_EQ(now[file], it->second) << name << "/" << file;
    }
    for (const auto& [file, outcome] : expected)
      if (!now.count(file)) ADD_FAILURE() << name << "/expected.txt names " << file << ", which is not there";
    if (write) {
      std::ofstream out(dir / "expected.txt");
      out << "# " << name << ": what each kept input does now (tests/test_fuzz_regressions.cpp)\n";
      for (const auto& [file, outcome] : now) out << file << '\t' << outcome << '\n';
    }
  }
  std::printf("replayed %zu kept inputs over %zu targets\n", replayed, targets().size());
  EXPECT_GE(replayed, 6u);
}

}  // namespace
