// SPDX-License-Identifier: MIT
// A training set from folder trees of motion files (what `vmp dataset` makes): every .bvh, .amc (with
// its .asf) and AMASS-style .npz converted to SMPL at one frame rate (cached: a file is converted again
// only when it changed), split into training and validation by take, never by frame (the same CMU take
// in several conversions, 02_01.bvh / 02_01.amc, is one take and lands on one side), with whole subjects
// and actions held out on request, the split written to dataset.json so that a run can be repeated, each
// training clip's sampling weight balanced by source and kind of motion (motion_kind.h), and a summary
// per source.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "vmp/body/body_model.h"

namespace vmp {

struct DatasetClip {
  std::string source;   // the motion file, as found
  std::string group;    // its source: the folder under the root it was found in (e.g. "cmu-daz", "bandai")
  std::string take;     // what the split keeps together (e.g. "cmu 02_01", "bandai/dataset-1_walk_normal_001")
  std::string file;     // the converted .npz, relative to the dataset folder
  std::string split;    // "train" or "validation"
  std::string terms;    // the first line of the nearest LICENSE file above it, if any
  std::string subject;  // who performed it, as motion_kind.h names it ("cmu 02", "hdm05 mm", "bandai")
  std::string action;   // the class its name gives ("walk-back", "squat1Reps"), or ""
  std::string kind;     // its broad kind (motion_kinds())
  double weight = 0;    // training clips: its share of the windows drawn (balanced_weights); 0 for validation
  uint32_t frames = 0;
  double minutes = 0;
  uint64_t source_bytes = 0;
  int64_t source_mtime = 0;  // seconds since 1970; with source_bytes: whether the cached conversion is still the file's
};

struct DatasetOptions {
  double fps = 25;
  double validation = 0.1;  // the share of takes held out
  uint64_t seed = 0;        // which takes: a hash of (seed, take), so adding files moves no other take
  // Takes always held out (e.g. "cmu 131_01", the quick start clip's motion), whatever the hash or an
  // earlier run said.
  std::vector<std::string> held_out_takes;
  // Subjects ("hdm05 mm") and actions ("rotateArmsBothBackward1Reps") whose every take is held out: a
  // validation that measures what a new user meets, a person and a kind of motion never trained on.
  std::vector<std::string> held_out_subjects, held_out_actions;
  std::function<void(size_t done, size_t total)> progress;
};

struct DatasetReport {
  std::vector<DatasetClip> clips;
  std::vector<std::string> failures;  // "path: why", for files that would not convert (left out)
  size_t converted = 0, cached = 0;
};

// The take a file belongs to: CMU's subject_take ("SS_TT" leading its name) for any conversion, else
// the group and the file's stem.
std::string take_of(const std::string& group, const std::string& stem);

struct DatasetIndex {
  double fps = 0;
  std::vector<DatasetClip> clips;
};

// The dataset.json of a dataset folder. Throws engine::Error when it is missing or malformed (`remedy`
// ends the message of a malformed one: what to do about it).
DatasetIndex read_dataset_index(const std::string& dir, const std::string& remedy = "");

// Walks `roots`, converts into `out`/clips/, keeps the split of takes already in `out`/dataset.json,
// writes dataset.json (atomically). Throws engine::Error for a root that is not a folder or no motion
// files at all; a file that fails is reported and left out.
DatasetReport build_dataset(const std::vector<std::string>& roots, const std::string& out, const BodyModel& body,
                            const DatasetOptions& options);

}  // namespace vmp
