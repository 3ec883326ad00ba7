// SPDX-License-Identifier: MIT
// BVH motion files (the CMU clips in ../shared/data/cmu): the joint hierarchy with offsets and
// channels, the frames, and forward kinematics to world joint positions.
#pragma once
#include <array>
#include <iosfwd>
#include <string>
#include <vector>

#include "vmp/math/geometry.h"

namespace vmp {

struct BvhJoint {
  std::string name;
  int parent = -1;
  std::array<double, 3> offset{0, 0, 0};
  std::vector<std::string> channels;  // e.g. Xposition, Zrotation (applied in the listed order)
  int first_channel = 0;              // index of its first value in a frame
  bool end_site = false;              // an "End Site": no channels, only an offset
  bool channels_declared = false;     // parsing: its CHANNELS line was seen (one is allowed)
};

struct BvhMotion {
  std::vector<BvhJoint> joints;
  size_t channels_per_frame = 0;
  double frame_time = 0;
  std::vector<std::vector<double>> frames;
  int find(const std::string& name) const;  // -1 if absent
  // World positions [joints][3] of one frame: world = parent_world * [R | t], with the rotation channels
  // composed in their listed order (degrees) and t the offset, each axis with a position channel taking
  // that channel's value instead (it is the whole local translation: the Bandai Namco files give every
  // joint position channels that repeat its offset; CMU's give only the root, whose offset is zero).
  std::vector<geo::Vec> world_positions(size_t frame) const;
};

// Throws engine::Error naming the file and the line on malformed input.
BvhMotion load_bvh(const std::string& path);
// The same from a stream; `what` names it in errors.
BvhMotion parse_bvh(std::istream& in, const std::string& what);

}  // namespace vmp
