// SPDX-License-Identifier: MIT
// Skeletons of other motion capture rigs mapped onto SMPL's 24 joints: per rig, which of its joints
// (or End Sites, named "<joint>_end") stands at each SMPL joint, and its length unit. A table is
// data: the rigs of ../shared/data are built in (the README's "Motion files" lists them), a user's
// own comes from a JSON file (`--rig map.json`), and both go through the same code. A BVH file is
// matched to the first built-in rig whose joints it all has.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "vmp/io/bvh.h"
#include "vmp/math/geometry.h"

namespace vmp {

struct RigMap {
  std::string name;                    // e.g. "cmu-motionbuilder"
  std::string description;             // where such files come from
  double metres_per_unit = 1;          // the file's lengths times this are metres
  std::array<std::string, 24> joints;  // SMPL joint j <- this joint of the rig (several may share one)
};

const std::vector<RigMap>& known_rigs();
// The built-in rig of that name; throws engine::Error when there is none.
const RigMap& known_rig(const std::string& name);

// The built-in rig whose every mapped joint is in `bvh`. Throws engine::Error naming `what`, the
// nearest rig and the SMPL joints it could not place (their rig joints missing) when none fits.
const RigMap& recognise_rig(const BvhMotion& bvh, const std::string& what);

// A user's rig from JSON: {"name": "...", "metres_per_unit": 0.01, "joints": {"pelvis": "Hips", ...}}
// with all 24 SMPL joint names (vmp/motion/smpl_bvh.h's smpl_joint_names) as keys. Throws
// engine::Error naming the file and what is wrong.
RigMap load_rig_map(const std::string& path);
RigMap parse_rig_map(const std::string& json_text, const std::string& what);

// The world positions of one frame at SMPL's 24 joints, in metres. Throws engine::Error naming the
// rig joints `bvh` lacks.
std::vector<geo::Vec> rig_positions_as_smpl(const BvhMotion& bvh, const RigMap& rig, size_t frame);

}  // namespace vmp
