// SPDX-License-Identifier: MIT
// CMU's own motion capture format (Acclaim): an .asf skeleton (bones with a direction, a length, an
// axis frame and their degrees of freedom, and the hierarchy) and .amc motions (per frame, the root's
// translation and rotation and each bone's dof values). vmp/motion/asf_motion.h turns them into a
// BVH-like skeleton the rigs of vmp/motion/rigs.h map onto SMPL.
#pragma once
#include <iosfwd>
#include <string>
#include <vector>

#include "vmp/math/geometry.h"

namespace vmp {

struct AsfBone {
  std::string name;
  geo::Vec direction{0, 0, 0};  // unit, in the skeleton's rest frame
  double length = 0;            // in the file's length units
  geo::Vec axis{0, 0, 0};       // the bone's frame: rotations in degrees about...
  std::string axis_order = "XYZ";  // ...these axes, applied in this order (fixed axes)
  std::vector<char> dofs;       // 'x', 'y', 'z': rotations the .amc gives, in its order
  int parent = -1;              // index into AsfSkeleton::bones; -1: the root
};

struct AsfSkeleton {
  double length_unit = 1;   // :units length: a length in the file times 0.0254 / length_unit is metres
  bool degrees = true;      // :units angle deg (else rad)
  std::vector<std::string> root_order;  // e.g. TX TY TZ RX RY RZ: the root's values in an .amc line
  geo::Vec root_axis{0, 0, 0};
  std::string root_axis_order = "XYZ";
  std::vector<AsfBone> bones;  // parents before children
  int find(const std::string& name) const;  // -1 if absent
  double metres_per_unit() const { return 0.0254 / length_unit; }
};

struct AmcMotion {
  std::vector<std::vector<double>> root;   // [frames][root_order.size()]
  std::vector<std::vector<double>> bones;  // [frames][sum of dofs], bone by bone in skeleton order
  size_t frames() const { return root.size(); }
};

// Throw engine::Error naming `what` and the line on malformed input.
AsfSkeleton parse_asf(std::istream& in, const std::string& what);
AsfSkeleton load_asf(const std::string& path);
// Every frame must give the root and every bone with dofs, with as many values as it has dofs.
AmcMotion parse_amc(std::istream& in, const AsfSkeleton& skeleton, const std::string& what);
AmcMotion load_amc(const std::string& path, const AsfSkeleton& skeleton);

}  // namespace vmp
