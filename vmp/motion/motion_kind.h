// SPDX-License-Identifier: MIT
// What a training clip is, for a split and a sampler that cover kinds of motion rather than minutes:
// who performed it (the subject a split holds out whole), the action its source names (the finest
// class a split holds out whole), and its broad kind (the rows of the per-kind report). Names come
// from the sources' own file-naming conventions (../shared/data/README.md); where a name says
// nothing (CMU's numbered takes) the kind is read off the motion's root path.
#pragma once
#include <string>
#include <vector>

#include "vmp/io/motion_clip.h"

namespace vmp {

// The broad kinds, in report order.
const std::vector<std::string>& motion_kinds();

// "cmu 02" (CMU subject, whichever conversion), "hdm05 mm" (HDM05 actor), "bandai" (one actor for
// both Bandai datasets), else the group.
std::string subject_of(const std::string& group, const std::string& stem);

// The action a file's name gives: Bandai's content ("walk-back"), HDM05's class ("squat1Reps"), a CMU
// named set ("salsa"); "" for CMU's numbered takes and anything else unnamed.
std::string action_of(const std::string& group, const std::string& stem);

// One of motion_kinds(): from the action where there is one, else from the motion's root: a root that
// rises well above its median height is "jumps and hops", one that travels is "walks and runs".
std::string kind_of(const std::string& action, const MotionClip& motion);

struct WeightedClip {
  std::string database;  // what the balance is over first: "cmu", "bandai", "hdm05", ...
  std::string kind;
  double minutes = 0;
};

// Sampling weights (summing to 1) that balance by source database and, within each, by kind: each
// database's share goes as the square root of its minutes, each kind's share within it as the square
// root of the kind's minutes, and clips within a (database, kind) cell in proportion to their length.
// The square roots temper the balance: a rare kind is drawn far more often than its minutes say, but a
// 10-second cell does not get as much as a 10-minute one.
std::vector<double> balanced_weights(const std::vector<WeightedClip>& clips);

// The database a group belongs to: the CMU conversions are one ("cmu"), Bandai's two datasets one.
std::string database_of(const std::string& group);

}  // namespace vmp
