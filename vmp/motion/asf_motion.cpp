// SPDX-License-Identifier: MIT
#include "vmp/motion/asf_motion.h"

#include <algorithm>
#include <filesystem>

#include "engine/error.h"
#include "vmp/motion/clips.h"
#include "vmp/motion/rigs.h"
#include "vmp/motion/smpl_bvh.h"

namespace vmp {
namespace {

using geo::Mat;

// Rotations about fixed axes applied in `order`: R = R(order[n-1]) ... R(order[0]).
Mat fixed_axes(const std::string& order, const double* angles, double to_radians) {
  Mat r(1.0);
  for (size_t k = 0; k < order.size(); ++k) r = geo::axis_rotation(order[k], angles[k] * to_radians) * r;
  return r;
}

void append_euler_zyx(const Mat& m, std::vector<double>& row) {
  float R[9];
  geo::to_rows(m, R);
  const auto e = matrix_to_euler_zyx(R);
  row.insert(row.end(), e.begin(), e.end());
}

}  // namespace

BvhMotion bvh_from_asf_amc(const AsfSkeleton& sk, const AmcMotion& amc, double fps) {
  if (!(fps > 0)) VMP_FAIL("bvh_from_asf_amc: the frame rate must be positive");
  const double to_rad = sk.degrees ? M_PI / 180 : 1.0;
  BvhMotion b;
  BvhJoint root;
  root.name = "root";
  root.channels = {"Xposition", "Yposition", "Zposition", "Zrotation", "Yrotation", "Xrotation"};
  b.joints.push_back(root);
  std::vector<int> joint_of(sk.bones.size());
  for (size_t i = 0; i < sk.bones.size(); ++i) {
    const AsfBone& bone = sk.bones[i];
    BvhJoint j;
    j.name = bone.name;
    j.parent = bone.parent < 0 ? 0 : joint_of[bone.parent];
    if (bone.parent >= 0) {
      const AsfBone& p = sk.bones[bone.parent];
      for (int k = 0; k < 3; ++k) j.offset[k] = p.length * p.direction[k];
    }
    j.channels = {"Zrotation", "Yrotation", "Xrotation"};
    j.first_channel = int(6 + 3 * i);
    joint_of[i] = int(b.joints.size());
    b.joints.push_back(j);
  }
  for (size_t i = 0; i < sk.bones.size(); ++i) {  // the leaves' ends (e.g. the fingers' tips)
    const bool leaf = std::none_of(sk.bones.begin(), sk.bones.end(), [&](const AsfBone& c) { return c.parent == int(i); });
    if (!leaf) continue;
    BvhJoint end;
    end.name = sk.bones[i].name + "_end";
    end.parent = joint_of[i];
    end.end_site = true;
    for (int k = 0; k < 3; ++k) end.offset[k] = sk.bones[i].length * sk.bones[i].direction[k];
    b.joints.push_back(end);
  }
  b.channels_per_frame = 6 + 3 * sk.bones.size();
  b.frame_time = 1.0 / fps;

  // Each bone's frame C and its inverse, once.
  std::vector<Mat> C(sk.bones.size());
  for (size_t i = 0; i < sk.bones.size(); ++i) C[i] = fixed_axes(sk.bones[i].axis_order, &sk.bones[i].axis[0], to_rad);
  const Mat C_root = fixed_axes(sk.root_axis_order, &sk.root_axis[0], to_rad);
  b.frames.reserve(amc.frames());
  for (size_t t = 0; t < amc.frames(); ++t) {
    std::vector<double> row;
    row.reserve(b.channels_per_frame);
    double translation[3] = {0, 0, 0}, angles[3] = {0, 0, 0};
    std::string order;
    for (size_t k = 0; k < sk.root_order.size(); ++k) {
      const std::string& o = sk.root_order[k];
      if (o[0] == 'T') translation[o[1] - 'X'] = amc.root[t][k];
      else angles[order.size()] = amc.root[t][k], order += o[1];
    }
    row.insert(row.end(), translation, translation + 3);
    append_euler_zyx(C_root * fixed_axes(order, angles, to_rad) * glm::transpose(C_root), row);
    size_t at = 0;
    for (size_t i = 0; i < sk.bones.size(); ++i) {
      const AsfBone& bone = sk.bones[i];
      double v[3] = {0, 0, 0};
      std::string dof_order;
      for (size_t k = 0; k < bone.dofs.size(); ++k) v[k] = amc.bones[t][at + k], dof_order += bone.dofs[k];
      at += bone.dofs.size();
      append_euler_zyx(C[i] * fixed_axes(dof_order, v, to_rad) * glm::transpose(C[i]), row);
    }
    b.frames.push_back(std::move(row));
  }
  return b;
}

MotionClip motion_from_asf_amc(const std::string& asf_path, const std::string& amc_path, const BodyModel& body, double fps) {
  const AsfSkeleton sk = load_asf(asf_path);
  const AmcMotion amc = load_amc(amc_path, sk);
  RigMap rig = known_rig("cmu-asf-amc");
  rig.metres_per_unit = sk.metres_per_unit();
  return motion_from_bvh(bvh_from_asf_amc(sk, amc, fps), body, amc_path, &rig);
}

std::string asf_beside(const std::string& amc_path) {
  namespace fs = std::filesystem;
  const fs::path amc(amc_path);
  const std::string stem = amc.stem().string();
  const fs::path folder = amc.has_parent_path() ? amc.parent_path() : fs::path(".");
  std::error_code ec;
  // The skeleton is named by a prefix of the clip's name up to an underscore: the subject for CMU
  // (01.asf for 01_02.amc), the actor for HDM05 (HDM_bd.asf for HDM_bd_kick_001_120.amc). The
  // longest such prefix with a file wins.
  for (size_t end = stem.rfind('_'); end != std::string::npos && end > 0; end = stem.rfind('_', end - 1)) {
    const fs::path named = folder / (stem.substr(0, end) + ".asf");
    if (fs::exists(named, ec)) return named.string();
  }
  std::vector<std::string> found;
  for (const auto& e : fs::directory_iterator(folder, ec))
    if (e.path().extension() == ".asf") found.push_back(e.path().string());
  if (found.size() == 1) return found[0];
  VMP_FAIL(amc_path + ": an .amc motion needs its .asf skeleton, and " +
           (found.empty() ? std::string("there is none beside it") : "there are several beside it") +
           ": give it, e.g. vmp convert SKELETON.asf " + amc_path + " -o OUT.npz");
}

}  // namespace vmp
