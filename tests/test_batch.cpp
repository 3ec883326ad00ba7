// SPDX-License-Identifier: MIT
// Batch capture's bookkeeping (vmp/capture/batch.h): manifests as files and folders, shards from
// --shard and from Slurm's array variables, stable output names, and what counts as complete. The
// whole batch runs in test_vmp_tool (one process) and in batch_on_slurm (a real Slurm array).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>

#include "tests/kernel_check.h"
#include "vmp/capture/batch.h"

namespace fs = std::filesystem;
namespace {

using vmp_test::error_of;

std::string dir() { return testing::TempDir() + "/vmp_batch"; }

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

class Batch : public testing::Test {
 protected:
  void SetUp() override {
    fs::remove_all(dir());
    fs::create_directories(dir() + "/videos/sub");
    for (const char* name : {"b.mp4", "a.MOV", "c.avi", "notes.txt", "sub/d.mp4"}) write(dir() + "/videos/" + name, "x");
    for (const char* v : {"SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_MIN", "SLURM_ARRAY_TASK_MAX"})
      unsetenv(v);
  }
};

TEST_F(Batch, ManifestFileKeepsOrderSkipsCommentsAndResolvesRelativePaths) {
  write(dir() + "/list.txt", "# a corpus\n\nvideos/b.mp4\n  videos/a.MOV  \n/abs/clip.mp4\r\n");
  const auto m = vmp::read_manifest(dir() + "/list.txt");
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m[0], dir() + "/videos/b.mp4");
  EXPECT_EQ(m[1], dir() + "/videos/a.MOV");
  EXPECT_EQ(m[2], "/abs/clip.mp4");
}

TEST_F(Batch, ManifestFolderListsItsVideosByName) {
  const auto m = vmp::read_manifest(dir() + "/videos");
  ASSERT_EQ(m.size(), 3u);  // not notes.txt, not the subfolder's
  EXPECT_EQ(fs::path(m[0]).filename(), "a.MOV");
  EXPECT_EQ(fs::path(m[1]).filename(), "b.mp4");
  EXPECT_EQ(fs::path(m[2]).filename(), "c.avi");
}

TEST_F(Batch, BadManifestsAreClearErrors) {
  write(dir() + "/empty.txt", "# nothing\n\n");
  write(dir() + "/twice.txt", "videos/b.mp4\nvideos/c.avi\nvideos/b.mp4\n");
  fs::create_directories(dir() + "/no_videos");
  EXPECT_NE(error_of([] { vmp::read_manifest(dir() + "/missing.txt"); }).find("cannot read the manifest"), std::string::npos);
  EXPECT_NE(error_of([] { vmp::read_manifest(dir() + "/empty.txt"); }).find("lists no video"), std::string::npos);
  EXPECT_NE(error_of([] { vmp::read_manifest(dir() + "/twice.txt"); }).find("twice.txt:3: videos/b.mp4 is listed twice"),
            std::string::npos);
  EXPECT_NE(error_of([] { vmp::read_manifest(dir() + "/no_videos"); }).find("holds no video file"), std::string::npos);
}

TEST_F(Batch, ShardsSplitEveryEntryExactlyOnce) {
  for (size_t n : {0u, 1u, 2u, 7u, 13u})
    for (uint32_t count : {1u, 2u, 3u, 4u, 16u}) {
      std::multiset<size_t> taken;
      for (uint32_t i = 0; i < count; ++i)
        for (size_t e : vmp::shard_entries(n, {i, count})) taken.insert(e);
      ASSERT_EQ(taken.size(), n) << n << " over " << count;
      for (size_t e = 0; e < n; ++e) ASSERT_EQ(taken.count(e), 1u) << e;
    }
  EXPECT_EQ(vmp::shard_entries(7, {1, 3}), (std::vector<size_t>{1, 4}));
}

TEST_F(Batch, ShardOptionIsIOverN) {
  const vmp::Shard s = vmp::parse_shard("2/5");
  EXPECT_EQ(s.index, 2u);
  EXPECT_EQ(s.count, 5u);
  for (const char* bad : {"5/5", "0/0", "1", "a/b", "-1/4", "1/4x", "1/-4"})
    EXPECT_NE(error_of([&] { vmp::parse_shard(bad); }).find("expected I/N"), std::string::npos) << bad;
}

TEST_F(Batch, SlurmArrayVariablesMakeTheShard) {
  EXPECT_EQ(vmp::shard_from_environment().count, 1u);  // not in an array job: everything
  setenv("SLURM_ARRAY_TASK_ID", "7", 1);
  setenv("SLURM_ARRAY_TASK_MIN", "5", 1);
  setenv("SLURM_ARRAY_TASK_MAX", "8", 1);
  setenv("SLURM_ARRAY_TASK_COUNT", "4", 1);
  const vmp::Shard s = vmp::shard_from_environment();  // --array=5-8: task 7 is the third of four
  EXPECT_EQ(s.index, 2u);
  EXPECT_EQ(s.count, 4u);
  setenv("SLURM_ARRAY_TASK_MAX", "11", 1);  // --array=5-11:2 has 4 tasks too, but not one per index
  EXPECT_NE(error_of([] { vmp::shard_from_environment(); }).find("not one per index"), std::string::npos);
  setenv("SLURM_ARRAY_TASK_COUNT", "four", 1);
  EXPECT_NE(error_of([] { vmp::shard_from_environment(); }).find("is not a non-negative number"), std::string::npos);
}

TEST_F(Batch, OutputNamesAreStableReadableAndDistinct) {
  const std::string a = vmp::output_folder_name("clips/walk 01.mp4");
  EXPECT_EQ(a, vmp::output_folder_name("clips/walk 01.mp4"));
  EXPECT_EQ(a.substr(0, 8), "walk_01-");
  EXPECT_EQ(a.size(), 16u);
  // The same name in two folders gets two output folders.
  EXPECT_NE(vmp::output_folder_name("a/walk.mp4"), vmp::output_folder_name("b/walk.mp4"));
  // Pinned: a rerun of a batch written by an earlier vmp must find its folders again.
  EXPECT_EQ(vmp::output_folder_name("v0.mp4"), "v0-832a3989");
  EXPECT_EQ(vmp::output_folder_name(".hidden.mp4").rfind("video.hidden-", 0), 0u);
}

TEST_F(Batch, OutputsAreCompleteOnlyWithEveryFile) {
  const std::string d = dir() + "/out";
  fs::create_directories(d);
  EXPECT_FALSE(vmp::capture_outputs_complete(d));
  for (size_t i = 0; i < vmp::capture_output_files().size(); ++i) {
    EXPECT_FALSE(vmp::capture_outputs_complete(d));
    write(d + "/" + vmp::capture_output_files()[i], "x");
  }
  EXPECT_TRUE(vmp::capture_outputs_complete(d));
  EXPECT_FALSE(vmp::capture_outputs_complete(d, {"overlay.mp4"})) << "an output asked for and missing";
  write(d + "/overlay.mp4", "x");
  EXPECT_TRUE(vmp::capture_outputs_complete(d, {"overlay.mp4"}));
  fs::remove(d + "/motion.json");
  EXPECT_FALSE(vmp::capture_outputs_complete(d));
}

}  // namespace
