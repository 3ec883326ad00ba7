// SPDX-License-Identifier: MIT
#include "vmp/motion/rigs.h"

#include <nlohmann/json.hpp>

#include "engine/error.h"
#include "vmp/io/json_file.h"
#include "vmp/motion/smpl_bvh.h"

namespace vmp {
namespace {

// Where a rig has fewer spine joints than SMPL (one chest for spine2 and spine3), or no hand end,
// two SMPL joints name the same point: the retargeting then turns the bone between them with its
// parent (vmp/motion/retarget.h).
std::vector<RigMap> built_in_rigs() {
  return {
      {"smpl",
       "vmp's own BVH (capture's motion.bvh, convert --bvh): SMPL's 24 joints by name, metres",
       1.0,
       {"pelvis", "left_hip", "right_hip", "spine1", "left_knee", "right_knee", "spine2", "left_ankle", "right_ankle",
        "spine3", "left_foot", "right_foot", "neck", "left_collar", "right_collar", "head", "left_shoulder",
        "right_shoulder", "left_elbow", "right_elbow", "left_wrist", "right_wrist", "left_hand", "right_hand"}},
      {"cmu-3dsmax",
       "CMU in the 3dsMax-friendly BVH conversion (31 joints; ../shared/data/cmu, rescaled to metres)",
       1.0,
       {"Hips", "LeftHip", "RightHip", "lowerback", "LeftKnee", "RightKnee", "Chest", "LeftAnkle", "RightAnkle",
        "Chest2", "LeftToe", "RightToe", "Neck", "LeftCollar", "RightCollar", "Head", "LeftShoulder", "RightShoulder",
        "LeftElbow", "RightElbow", "LeftWrist", "RightWrist", "lhand", "rhand"}},
      {"cmu-motionbuilder",
       "CMU in the MotionBuilder-friendly BVH conversion (31 joints, CMU's own units: 0.0254 / 0.45 m)",
       0.0254 / 0.45,
       {"Hips", "LeftUpLeg", "RightUpLeg", "LowerBack", "LeftLeg", "RightLeg", "Spine", "LeftFoot", "RightFoot",
        "Spine1", "LeftToeBase", "RightToeBase", "Neck1", "LeftShoulder", "RightShoulder", "Head", "LeftArm",
        "RightArm", "LeftForeArm", "RightForeArm", "LeftHand", "RightHand", "LeftFingerBase", "RightFingerBase"}},
      {"cmu-daz",
       "CMU in the Daz-friendly BVH conversion (42 joints with fingers and eyes, centimetres)",
       0.01,
       {"hip", "lThigh", "rThigh", "abdomen", "lShin", "rShin", "chest", "lFoot", "rFoot", "chest", "lFoot_end",
        "rFoot_end", "neck", "lCollar", "rCollar", "head", "lShldr", "rShldr", "lForeArm", "rForeArm", "lHand", "rHand",
        "lMid1", "rMid1"}},
      {"cmu-asf-names",
       "CMU BVH named with the ASF's bones (lfemur, ltibia, ...; some Daz-friendly takes), CMU's own units",
       0.0254 / 0.45,
       {"hip", "lfemur", "rfemur", "lowerback", "ltibia", "rtibia", "upperback", "lfoot", "rfoot", "thorax", "ltoes",
        "rtoes", "upperneck", "lclavicle", "rclavicle", "head", "lhumerus", "rhumerus", "lradius", "rradius", "lwrist",
        "rwrist", "lhand", "rhand"}},
      {"cmu-asf-amc",
       "CMU's own ASF/AMC (vmp/motion/asf_motion.h makes a joint \"root\" and one per bone; the unit is the "
       "ASF's, 0.0254 / 0.45 m in CMU's files)",
       0.0254 / 0.45,
       {"root", "lfemur", "rfemur", "lowerback", "ltibia", "rtibia", "upperback", "lfoot", "rfoot", "thorax", "ltoes",
        "rtoes", "upperneck", "lclavicle", "rclavicle", "head", "lhumerus", "rhumerus", "lradius", "rradius", "lwrist",
        "rwrist", "lhand", "rhand"}},
      {"bandai-namco",
       "Bandai Namco Research Motiondataset (22 joints, 6 channels each, centimetres)",
       0.01,
       {"Hips", "UpperLeg_L", "UpperLeg_R", "Spine", "LowerLeg_L", "LowerLeg_R", "Chest", "Foot_L", "Foot_R", "Chest",
        "Toes_L", "Toes_R", "Neck", "Shoulder_L", "Shoulder_R", "Head", "UpperArm_L", "UpperArm_R", "LowerArm_L",
        "LowerArm_R", "Hand_L", "Hand_R", "Hand_L_end", "Hand_R_end"}},
  };
}

// A joint, or an End Site by "<parent>_end"; -1 if absent.
int find_point(const BvhMotion& bvh, const std::string& name) {
  for (size_t i = 0; i < bvh.joints.size(); ++i)
    if (bvh.joints[i].name == name) return int(i);
  return -1;
}

// The SMPL joints of `rig` that `bvh` cannot place, as "smpl_name (rig joint)".
std::vector<std::string> unplaced(const BvhMotion& bvh, const RigMap& rig) {
  std::vector<std::string> out;
  for (int j = 0; j < 24; ++j)
    if (find_point(bvh, rig.joints[j]) < 0) out.push_back(std::string(smpl_joint_names()[j]) + " (" + rig.joints[j] + ")");
  return out;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

const std::vector<RigMap>& known_rigs() {
  static const std::vector<RigMap> rigs = built_in_rigs();
  return rigs;
}

const RigMap& known_rig(const std::string& name) {
  for (const RigMap& rig : known_rigs())
    if (rig.name == name) return rig;
  VMP_FAIL("no built-in rig is called " + name);
}

const RigMap& recognise_rig(const BvhMotion& bvh, const std::string& what) {
  const RigMap* nearest = nullptr;
  std::vector<std::string> nearest_missing;
  for (const RigMap& rig : known_rigs()) {
    std::vector<std::string> missing = unplaced(bvh, rig);
    if (missing.empty()) return rig;
    if (!nearest || missing.size() < nearest_missing.size()) nearest = &rig, nearest_missing = std::move(missing);
  }
  std::string rigs;
  for (const RigMap& rig : known_rigs()) rigs += (rigs.empty() ? "" : ", ") + rig.name;
  VMP_FAIL(what + ": its skeleton is none of the rigs vmp knows (" + rigs + "); nearest is " + nearest->name +
           ", but these SMPL joints have no joint of that name: " + joined(nearest_missing) +
           ". Map the skeleton yourself with --rig map.json (docs/FORMATS.md: Motion files)");
}

RigMap parse_rig_map(const std::string& text, const std::string& what) {
  using nlohmann::json;
  const json j = parse_json(text, what);
  if (!j.is_object()) VMP_FAIL(what + ": a rig map is a JSON object with \"joints\" (and \"metres_per_unit\", \"name\")");
  RigMap rig;
  rig.name = what;
  if (j.contains("name")) {
    if (!j["name"].is_string()) VMP_FAIL(what + ": \"name\" must be a string");
    rig.name = j["name"].get<std::string>();
  }
  rig.description = "the rig map " + what;
  if (j.contains("metres_per_unit")) {
    if (!j["metres_per_unit"].is_number() || !(j["metres_per_unit"].get<double>() > 0))
      VMP_FAIL(what + ": \"metres_per_unit\" must be a positive number (0.01 for centimetres)");
    rig.metres_per_unit = j["metres_per_unit"].get<double>();
  }
  if (!j.contains("joints") || !j["joints"].is_object())
    VMP_FAIL(what + ": \"joints\" must be an object from SMPL joint names to the rig's joint names");
  const auto& names = smpl_joint_names();
  std::vector<std::string> missing;
  for (int s = 0; s < 24; ++s) {
    const auto it = j["joints"].find(names[s]);
    if (it == j["joints"].end() || !it->is_string() || it->get<std::string>().empty()) {
      missing.push_back(names[s]);
      continue;
    }
    rig.joints[s] = it->get<std::string>();
  }
  if (!missing.empty()) VMP_FAIL(what + ": \"joints\" gives no rig joint (a non-empty string) for " + joined(missing));
  for (const auto& [key, value] : j["joints"].items()) {
    bool known = false;
    for (const char* n : names) known = known || key == n;
    if (!known) VMP_FAIL(what + ": \"" + key + "\" is not one of SMPL's 24 joint names");
  }
  return rig;
}

RigMap load_rig_map(const std::string& path) {
  return parse_rig_map(read_text_file(path, "the rig map '" + path + "'"), path);
}

std::vector<geo::Vec> rig_positions_as_smpl(const BvhMotion& bvh, const RigMap& rig, size_t frame) {
  int index[24];
  for (int j = 0; j < 24; ++j) {
    index[j] = find_point(bvh, rig.joints[j]);
    if (index[j] < 0) VMP_FAIL("the skeleton has none of rig " + rig.name + "'s joints " + joined(unplaced(bvh, rig)));
  }
  const auto world = bvh.world_positions(frame);
  std::vector<geo::Vec> out(24);
  for (int j = 0; j < 24; ++j) out[j] = world[index[j]] * rig.metres_per_unit;
  return out;
}

}  // namespace vmp
