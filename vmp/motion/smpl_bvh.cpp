// SPDX-License-Identifier: MIT
#include "vmp/motion/smpl_bvh.h"

#include <cmath>
#include <cstdio>
#include <string>

#include "engine/error.h"
#include "vmp/io/atomic_file.h"
#include "vmp/math/rotations.h"

namespace vmp {

const std::array<const char*, 24>& smpl_joint_names() {
  static const std::array<const char*, 24> names = {
      "pelvis",     "left_hip",    "right_hip",      "spine1",         "left_knee",  "right_knee",
      "spine2",     "left_ankle",  "right_ankle",    "spine3",         "left_foot",  "right_foot",
      "neck",       "left_collar", "right_collar",   "head",           "left_shoulder", "right_shoulder",
      "left_elbow", "right_elbow", "left_wrist",     "right_wrist",    "left_hand",  "right_hand"};
  return names;
}

std::array<double, 3> matrix_to_euler_zyx(const float* R) {
  // R = Rz Ry Rx: R[2][0] = -sin(y), R[1][0] / R[0][0] = tan(z), R[2][1] / R[2][2] = tan(x).
  const double deg = 180 / M_PI, s = -double(R[6]);
  if (std::fabs(s) > 1 - 1e-9) {  // gimbal lock: y = +-90 degrees, put all of the remaining turn in x
    const double y = s > 0 ? M_PI / 2 : -M_PI / 2;
    return {0, y * deg, std::atan2(-double(R[5]), double(R[4])) * deg};
  }
  return {std::atan2(double(R[3]), double(R[0])) * deg, std::asin(s) * deg, std::atan2(double(R[7]), double(R[8])) * deg};
}

void write_smpl_bvh(const std::string& path, const MotionClip& m, const std::vector<float>& J,
                    const std::vector<int32_t>& parents) {
  if (J.size() != 72 || parents.size() != 24) VMP_FAIL("write_smpl_bvh: 24 SMPL joints expected");
  if (m.frames == 0 || m.poses.size() != size_t(m.frames) * 72) VMP_FAIL("write_smpl_bvh: the motion has no frames");
  std::vector<std::vector<int>> children(24);
  for (int j = 1; j < 24; ++j) children[parents[j]].push_back(j);
  std::string out = "HIERARCHY\n";
  char line[256];
  // Depth-first, in the order the frame values will be written.
  std::vector<int> order;
  auto emit = [&](auto&& self, int j, int depth) -> void {
    const std::string pad(size_t(depth) * 2, ' ');
    const int p = j == 0 ? -1 : parents[j];
    const double off[3] = {p < 0 ? 0.0 : J[3 * j] - J[3 * p], p < 0 ? 0.0 : J[3 * j + 1] - J[3 * p + 1],
                           p < 0 ? 0.0 : J[3 * j + 2] - J[3 * p + 2]};
    out += pad + (p < 0 ? "ROOT " : "JOINT ") + smpl_joint_names()[j] + "\n" + pad + "{\n";
    std::snprintf(line, sizeof line, "%s  OFFSET %.6f %.6f %.6f\n", pad.c_str(), off[0], off[1], off[2]);
    out += line;
    out += pad + (p < 0 ? "  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
                        : "  CHANNELS 3 Zrotation Yrotation Xrotation\n");
    order.push_back(j);
    for (int c : children[j]) self(self, c, depth + 1);
    if (children[j].empty()) {  // a leaf: an End Site continuing the parent's bone a little
      double d[3] = {off[0], off[1], off[2]};
      const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      for (double& x : d) x = n > 1e-9 ? x / n * 0.05 : 0.0;
      std::snprintf(line, sizeof line, "%s  End Site\n%s  {\n%s    OFFSET %.6f %.6f %.6f\n%s  }\n", pad.c_str(), pad.c_str(),
                    pad.c_str(), d[0], d[1], d[2], pad.c_str());
      out += line;
    }
    out += pad + "}\n";
  };
  emit(emit, 0, 0);
  std::snprintf(line, sizeof line, "MOTION\nFrames: %u\nFrame Time: %.8f\n", m.frames, 1.0 / m.fps);
  out += line;
  for (uint32_t t = 0; t < m.frames; ++t) {
    for (int j : order) {
      float R[9];
      rot::axis_angle_to_matrix(&m.poses[size_t(t) * 72 + 3 * j], R);
      const auto e = matrix_to_euler_zyx(R);
      if (j == 0) {
        std::snprintf(line, sizeof line, "%.6f %.6f %.6f ", J[0] + m.trans[size_t(t) * 3], J[1] + m.trans[size_t(t) * 3 + 1],
                      J[2] + m.trans[size_t(t) * 3 + 2]);
        out += line;
      }
      std::snprintf(line, sizeof line, "%.5f %.5f %.5f ", e[0], e[1], e[2]);
      out += line;
    }
    out.back() = '\n';
  }
  write_file_atomically(path, out);
}

}  // namespace vmp
