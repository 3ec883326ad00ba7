// SPDX-License-Identifier: MIT
#include "vmp/motion/clips.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "engine/error.h"
#include "vmp/io/amass_npz.h"
#include "vmp/io/npz.h"
#include "vmp/math/geometry.h"
#include "vmp/math/rotations.h"
#include "vmp/motion/asf_motion.h"
#include "vmp/motion/retarget.h"
#include "vmp/motion/rigs.h"

namespace vmp {
namespace {

bool ends_with(const std::string& s, const std::string& e) {
  if (s.size() < e.size()) return false;
  for (size_t i = 0; i < e.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - e.size() + i])) != e[i]) return false;
  return true;
}


}  // namespace

std::vector<double> shaped_vertices(const BodyModel& body, const std::vector<float>& betas) {
  const auto& a = body.arrays;
  const size_t S = std::min<size_t>(betas.size(), a.S);
  std::vector<double> shaped(a.v_template.begin(), a.v_template.end());
  for (size_t i = 0; i < shaped.size(); ++i)
    for (size_t s = 0; s < S; ++s) shaped[i] += double(a.shapedirs[i * a.S + s]) * betas[s];
  return shaped;
}

std::vector<float> rest_joints_of(const BodyModel& body, const std::vector<float>& betas) {
  const auto& a = body.arrays;
  const std::vector<double> shaped = shaped_vertices(body, betas);
  std::vector<float> J(72, 0.f);
  for (int j = 0; j < 24; ++j)
    for (int k = 0; k < 3; ++k) {
      double s = 0;
      for (uint32_t v = 0; v < a.V; ++v) s += double(a.J_regressor[size_t(j) * a.V + v]) * shaped[3 * v + k];
      J[3 * j + k] = float(s);
    }
  return J;
}

MotionClip motion_from_bvh(const BvhMotion& bvh, const BodyModel& body, const std::string& what, const RigMap* given) {
  if (bvh.frames.empty()) VMP_FAIL(what + ": the motion has no frames");
  if (!(bvh.frame_time > 0)) VMP_FAIL(what + ": Frame Time must be positive");
  const RigMap& rig = given ? *given : recognise_rig(bvh, what);
  const std::vector<float> rest = rest_joints_of(body);  // retargeted onto the mean shape (betas 0)
  MotionClip m;
  m.frames = uint32_t(bvh.frames.size());
  m.fps = 1.0 / bvh.frame_time;
  m.betas.assign(10, 0.f);
  m.poses.resize(size_t(m.frames) * 72);
  m.trans.resize(size_t(m.frames) * 3);
  for (uint32_t t = 0; t < m.frames; ++t) {
    const SmplPose p = retarget_to_smpl(rig_positions_as_smpl(bvh, rig, t), rest, body.arrays.parents);
    for (int j = 0; j < 24; ++j) rot::matrix_to_axis_angle(&p.rotmats[9 * j], &m.poses[size_t(t) * 72 + 3 * j]);
    for (int k = 0; k < 3; ++k) m.trans[size_t(t) * 3 + k] = p.trans[k];
  }
  check_finite(m.poses, what);
  return m;
}

MotionClip load_motion(const std::string& path, const BodyModel& body, const RigMap* rig) {
  if (ends_with(path, ".npz")) return motion_from_npz(NpzFile(path), path);
  if (ends_with(path, ".bvh")) return motion_from_bvh(load_bvh(path), body, path, rig);
  if (ends_with(path, ".amc")) return motion_from_asf_amc(asf_beside(path), path, body);
  VMP_FAIL(path + ": not a motion file vmp reads (.npz with SMPL poses, a .bvh of a rig vmp knows or is given, or "
                  "an .amc with its .asf)");
}

void save_motion_npz(const std::string& path, const MotionClip& m, const std::map<std::string, std::vector<float>>& per_frame) {
  auto d = [](const std::vector<float>& v) { return std::vector<double>(v.begin(), v.end()); };
  std::map<std::string, NpzArray> arrays = {{"poses", {{m.frames, 72}, d(m.poses)}},
                                            {"trans", {{m.frames, 3}, d(m.trans)}},
                                            {"betas", {{uint64_t(m.betas.size())}, d(m.betas)}},
                                            {"mocap_framerate", {{}, {m.fps}}},
                                            {"gender", NpzArray::string(m.gender)}};
  for (const auto& [name, values] : per_frame) {
    if (values.size() != m.frames) VMP_FAIL("save_motion_npz: '" + name + "' needs one value per frame");
    if (arrays.count(name)) VMP_FAIL("save_motion_npz: '" + name + "' would replace one of the motion's own arrays");
    arrays[name] = NpzArray{{m.frames}, d(values)};
  }
  write_npz(path, arrays);
}

std::vector<float> motion_features(const MotionClip& m, uint32_t first, uint32_t count) {
  if (first + count > m.frames) VMP_FAIL("motion_features: frames past the end of the motion");
  std::vector<float> f(size_t(count) * kMotionFeatures);
  for (uint32_t t = 0; t < count; ++t) {
    float* row = &f[size_t(t) * kMotionFeatures];
    for (int k = 0; k < 3; ++k) row[k] = m.trans[size_t(first + t) * 3 + k] - m.trans[size_t(first) * 3 + k];
    for (int j = 0; j < 24; ++j) {
      float R[9];
      rot::axis_angle_to_matrix(&m.poses[size_t(first + t) * 72 + 3 * j], R);
      rot::matrix_to_rot6d(R, row + 3 + 6 * j);
    }
    for (int k = 0; k < 10; ++k) row[147 + k] = k < int(m.betas.size()) ? m.betas[k] : 0.f;
  }
  return f;
}

double canonical_heading(const std::vector<float>& f) {
  if (f.size() < kMotionFeatures) VMP_FAIL("canonical_heading: no frames");
  float R[9];
  rot::rot6d_to_matrix(&f[3], R);
  return std::atan2(double(R[2]), double(R[8]));  // forward = R (0, 0, 1): its x and z
}

void rotate_features(float* f, uint32_t frames, const float turn[9]) {
  float root[9];
  const geo::Mat M = geo::from_rows(turn);
  for (uint32_t t = 0; t < frames; ++t) {
    float* row = f + size_t(t) * kMotionFeatures;
    rot::rot6d_to_matrix(row + 3, root);
    geo::to_rows(M * geo::from_rows(root), root);
    rot::matrix_to_rot6d(root, row + 3);
    const geo::Vec x = M * geo::vec3(row);
    for (int k = 0; k < 3; ++k) row[k] = float(x[k]);
  }
}

uint32_t mirror_smpl_joint(uint32_t j) {
  // Pelvis, then left/right hip, spine1, knees, spine2, ankles, spine3, feet, neck, collars, head,
  // shoulders, elbows, wrists and hands: the sided joints come left before right.
  static constexpr uint8_t kMirror[24] = {0, 2, 1, 3, 5, 4, 6, 8, 7, 9, 11, 10, 12, 14, 13, 15, 17, 16, 19, 18, 21, 20, 23, 22};
  return j < 24 ? kMirror[j] : j;
}

void mirror_features(float* f, uint32_t frames) {
  // F R F flips the sign of R's entries (i, j) with exactly one of i, j = 0: in the 6D (rows 0 and 1)
  // entries 1, 2 (row 0) and 3 (row 1).
  static constexpr float kSign[6] = {1, -1, -1, -1, 1, 1};
  float rotations[144];
  for (uint32_t t = 0; t < frames; ++t) {
    float* row = f + size_t(t) * kMotionFeatures;
    row[0] = -row[0];
    std::copy_n(row + 3, 144, rotations);
    for (uint32_t j = 0; j < 24; ++j)
      for (int k = 0; k < 6; ++k) row[3 + 6 * j + k] = kSign[k] * rotations[6 * mirror_smpl_joint(j) + k];
  }
}

void turn_features(std::vector<float>& f, uint32_t frames, double yaw) {
  float R[9];
  geo::to_rows(geo::yaw_rotation(yaw), R);
  rotate_features(f.data(), frames, R);
}

std::vector<float> posing_features(const MotionClip& m, uint32_t first, uint32_t count, bool with_translation) {
  std::vector<float> f = motion_features(m, first, count);
  for (uint32_t t = 0; t < count; ++t)
    for (int k = 0; k < 3; ++k) f[size_t(t) * kMotionFeatures + k] = with_translation ? m.trans[size_t(first + t) * 3 + k] : 0.f;
  return f;
}

MotionClip motion_from_features(const std::vector<float>& f, uint32_t frames, double fps) {
  if (f.size() != size_t(frames) * kMotionFeatures) VMP_FAIL("motion_from_features: frames x 157 floats expected");
  MotionClip m;
  m.frames = frames;
  m.fps = fps;
  m.poses.resize(size_t(frames) * 72);
  m.trans.resize(size_t(frames) * 3);
  m.betas.assign(10, 0.f);
  for (uint32_t t = 0; t < frames; ++t) {
    const float* row = &f[size_t(t) * kMotionFeatures];
    for (int k = 0; k < 3; ++k) m.trans[size_t(t) * 3 + k] = row[k];
    for (int j = 0; j < 24; ++j) {
      float R[9];
      rot::rot6d_to_matrix(row + 3 + 6 * j, R);
      rot::matrix_to_axis_angle(R, &m.poses[size_t(t) * 72 + 3 * j]);
    }
    for (int k = 0; k < 10; ++k) m.betas[k] += row[147 + k] / float(frames);
  }
  return m;
}

MotionClip resample(const MotionClip& m, double fps, uint32_t frames) {
  if (!(fps > 0)) VMP_FAIL("resample: the frame rate must be positive");
  const double duration = (m.frames - 1) / m.fps;
  const uint32_t n = frames ? frames : uint32_t(std::floor(duration * fps + 1e-6)) + 1;
  if (std::fabs(fps - m.fps) < 1e-9 && n == m.frames) {
    MotionClip r = m;
    r.fps = fps;
    return r;
  }
  const std::vector<float> f = posing_features(m, 0, m.frames, true);
  std::vector<float> out(size_t(n) * kMotionFeatures);
  for (uint32_t t = 0; t < n; ++t) {
    const double src = std::min<double>(t * m.fps / fps, m.frames - 1);
    const uint32_t a = uint32_t(src), b = std::min(a + 1, m.frames - 1);
    const float w = float(src - a);
    for (uint32_t k = 0; k < kMotionFeatures; ++k)
      out[size_t(t) * kMotionFeatures + k] = (1 - w) * f[size_t(a) * kMotionFeatures + k] + w * f[size_t(b) * kMotionFeatures + k];
  }
  MotionClip r = motion_from_features(out, n, fps);
  r.betas = m.betas;
  r.gender = m.gender;
  return r;
}

}  // namespace vmp
