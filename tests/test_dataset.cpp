// SPDX-License-Identifier: MIT
// The training set builder (vmp/motion/dataset.h) on a folder tree made here: one take in two formats
// lands on one side of the split; a rerun converts nothing and keeps every side; a new file moves no
// other take; a broken file is left out and named; the terms come from the nearest LICENSE; the
// converted clips are the motions at the asked rate.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/error.h"
#include "vmp/body/synthetic_body.h"
#include "vmp/motion/clips.h"
#include "vmp/motion/dataset.h"
#include "vmp/motion/motion_kind.h"
#include "vmp/motion/smpl_bvh.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kWalk = std::string(VMP_SOURCE_DIR) + "/vmp/data/walk_131_01.npz";

const vmp::BodyModel& body() {
  static const vmp::SyntheticBody b = vmp::make_synthetic_body();
  return b.model;
}

json read_json(const fs::path& p) {
  std::ifstream in(p);
  json j;
  in >> j;
  return j;
}

std::map<std::string, std::string> sides(const json& doc) {
  std::map<std::string, std::string> s;
  for (const json& c : doc["clips"]) s[c["source"].get<std::string>()] = c["split"].get<std::string>();
  return s;
}

class Dataset : public testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::path(testing::TempDir()) / "vmp_dataset_root";
    out_ = fs::path(testing::TempDir()) / "vmp_dataset_out";
    fs::remove_all(root_);
    fs::remove_all(out_);
    fs::create_directories(root_ / "bvh");
    fs::create_directories(root_ / "npz" / "more");
    fs::create_directories(root_ / "licensed");
    const vmp::MotionClip walk = vmp::load_motion(kWalk, body());
    // CMU take 07_03 as vmp's own BVH and as an .npz: one take in two sources.
    vmp::write_smpl_bvh((root_ / "bvh" / "07_03.bvh").string(), walk, vmp::rest_joints_of(body(), walk.betas), body().arrays.parents);
    vmp::save_motion_npz((root_ / "npz" / "07_03.npz").string(), walk);
    for (int i = 0; i < 12; ++i) vmp::save_motion_npz((root_ / "npz" / "more" / ("clip_" + std::to_string(i) + ".npz")).string(), walk);
    vmp::save_motion_npz((root_ / "licensed" / "dance.npz").string(), walk);
    std::ofstream(root_ / "licensed" / "LICENSE") << "\nSome Licence 1.0, non-commercial\nmore text\n";
    std::ofstream(root_ / "npz" / "broken.npz") << "not an archive";
  }
  vmp::DatasetOptions options(double validation, uint64_t seed) const {
    vmp::DatasetOptions o;
    o.validation = validation;
    o.seed = seed;
    return o;
  }
  fs::path root_, out_;
};

TEST_F(Dataset, SplitsByTakeKeepsItsSidesAndCaches) {
  const vmp::DatasetReport r = vmp::build_dataset({root_.string()}, out_.string(), body(), options(0.5, 3));
  EXPECT_EQ(r.clips.size(), 15u);
  EXPECT_EQ(r.converted, 15u);
  ASSERT_EQ(r.failures.size(), 1u);
  EXPECT_NE(r.failures[0].find("broken.npz"), std::string::npos) << r.failures[0];
  const json doc = read_json(out_ / "dataset.json");
  EXPECT_EQ(doc["fps"], 25.0);
  std::map<std::string, std::string> take_side;
  size_t validation = 0;
  for (const json& c : doc["clips"]) {
    const std::string take = c["take"], split = c["split"];
    const auto [it, fresh] = take_side.emplace(take, split);
    EXPECT_EQ(it->second, split) << take << ": one take, one side";
    validation += split == "validation";
    // The clip is the motion at 25 fps (the walk is 25 fps already: the same frames).
    const vmp::MotionClip m = vmp::load_motion((out_ / c["file"].get<std::string>()).string(), body());
    EXPECT_EQ(m.frames, c["frames"].get<uint32_t>());
    EXPECT_DOUBLE_EQ(m.fps, 25.0);
  }
  EXPECT_EQ(take_side.count("cmu 07_03"), 1u);
  EXPECT_EQ(take_side.size(), 14u) << "07_03.bvh and 07_03.npz are one take";
  EXPECT_GT(validation, 0u);
  EXPECT_LT(validation, 15u);
  EXPECT_EQ(doc["summary"]["licensed"]["terms"], "Some Licence 1.0, non-commercial");
  EXPECT_EQ(doc["summary"]["npz"]["clips"], 13);
  EXPECT_EQ(doc["summary"]["bvh"]["clips"], 1);

  // Again: nothing converted, every side kept, even with another seed and share.
  const vmp::DatasetReport again = vmp::build_dataset({root_.string()}, out_.string(), body(), options(0.9, 99));
  EXPECT_EQ(again.converted, 0u);
  EXPECT_EQ(again.cached, 15u);
  EXPECT_EQ(sides(read_json(out_ / "dataset.json")), sides(doc));

  // A new file: only it is converted, and no other take moves.
  vmp::save_motion_npz((root_ / "npz" / "more" / "new.npz").string(), vmp::load_motion(kWalk, body()));
  const vmp::DatasetReport more = vmp::build_dataset({root_.string()}, out_.string(), body(), options(0.5, 3));
  EXPECT_EQ(more.converted, 1u);
  auto now = sides(read_json(out_ / "dataset.json"));
  EXPECT_EQ(now.size(), 16u);
  now.erase((root_ / "npz" / "more" / "new.npz").string());
  EXPECT_EQ(now, sides(doc));

  // A take named to be held out goes to validation, every one of its files, even one an earlier run
  // had in training; no other take moves.
  std::string trained;
  for (const json& c : doc["clips"])
    if (c["split"] == "train") trained = c["take"];
  ASSERT_FALSE(trained.empty());
  vmp::DatasetOptions hold = options(0.5, 3);
  hold.held_out_takes = {trained};
  vmp::build_dataset({root_.string()}, out_.string(), body(), hold);
  const json held = read_json(out_ / "dataset.json");
  EXPECT_EQ(held["held_out_takes"], json::array({trained}));
  for (const json& c : held["clips"]) {
    if (c["take"] == trained) {
      EXPECT_EQ(c["split"], "validation") << c["file"];
    } else if (now.count(c["source"].get<std::string>())) {
      EXPECT_EQ(c["split"], now.at(c["source"].get<std::string>())) << c["file"];
    }
  }
}

TEST_F(Dataset, HoldsOutSubjectsAndActionsAndWeighsTheTrainingClips) {
  vmp::DatasetOptions o = options(0.0, 3);
  o.held_out_subjects = {"cmu 07"};
  o.held_out_actions = {"dance"};  // licensed/dance.npz: an action only by its group's convention, so none
  vmp::build_dataset({root_.string()}, out_.string(), body(), o);
  const json doc = read_json(out_ / "dataset.json");
  EXPECT_EQ(doc["held_out_subjects"], json::array({"cmu 07"}));
  double train_weight = 0;
  size_t validation = 0;
  for (const json& c : doc["clips"]) {
    const bool subject_held = c["subject"] == "cmu 07";
    EXPECT_EQ(c["split"], subject_held ? "validation" : "train") << c["file"];
    validation += c["split"] == "validation";
    EXPECT_FALSE(c["kind"].get<std::string>().empty()) << c["file"];
    // The database the weights balance: CMU's conversions are one.
    EXPECT_EQ(c["database"], vmp::database_of(c["group"].get<std::string>())) << c["file"];
    if (c["split"] == "train") {
      EXPECT_GT(c["weight"].get<double>(), 0.0) << c["file"];
      train_weight += c["weight"].get<double>();
    } else {
      EXPECT_EQ(c["weight"].get<double>(), 0.0) << c["file"];
    }
  }
  EXPECT_EQ(validation, 2u) << "07_03.bvh and 07_03.npz";
  EXPECT_NEAR(train_weight, 1.0, 1e-9);
  // The walk's root travels: every clip of it is a walk, whichever way it was found.
  EXPECT_EQ(doc["clips"][0]["kind"], "walks and runs");
}

TEST_F(Dataset, TakesAndErrors) {
  EXPECT_EQ(vmp::take_of("cmu-daz", "02_01"), "cmu 02_01");
  EXPECT_EQ(vmp::take_of("cmu", "131_01_walk"), "cmu 131_01");
  EXPECT_EQ(vmp::take_of("cmu-asf-amc", "2_1"), "cmu 02_01");
  EXPECT_EQ(vmp::take_of("bandai", "dataset-1_walk_normal_001"), "bandai/dataset-1_walk_normal_001");
  EXPECT_EQ(vmp::take_of("x", "12_"), "x/12_");
  EXPECT_EQ(vmp::take_of("x", "99999999999_01"), "x/99999999999_01");  // too long for a CMU number (and for stoi)
  EXPECT_THROW(vmp::build_dataset({(root_ / "nowhere").string()}, out_.string(), body(), options(0.1, 0)), engine::Error);
  fs::create_directories(root_ / "empty");
  EXPECT_THROW(vmp::build_dataset({(root_ / "empty").string()}, out_.string(), body(), options(0.1, 0)), engine::Error);
  EXPECT_THROW(vmp::build_dataset({root_.string()}, out_.string(), body(), options(1.5, 0)), engine::Error);
}

}  // namespace
