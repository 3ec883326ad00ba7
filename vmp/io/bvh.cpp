// SPDX-License-Identifier: MIT
#include "vmp/io/bvh.h"

#include <cmath>
#include <fstream>
#include <istream>
#include <sstream>

#include "engine/error.h"
#include "vmp/math/geometry.h"

namespace vmp {
namespace {

using geo::Mat;

}  // namespace

int BvhMotion::find(const std::string& name) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name && !joints[i].end_site) return int(i);
  return -1;
}

std::vector<geo::Vec> BvhMotion::world_positions(size_t frame) const {
  const std::vector<double>& f = frames.at(frame);
  std::vector<Mat> R(joints.size());
  std::vector<geo::Vec> P(joints.size());
  for (size_t j = 0; j < joints.size(); ++j) {
    const BvhJoint& b = joints[j];
    Mat local(1.0);
    geo::Vec t(b.offset[0], b.offset[1], b.offset[2]);
    for (size_t c = 0; c < b.channels.size(); ++c) {
      const std::string& ch = b.channels[c];
      const double v = f[b.first_channel + c];
      if (ch.size() == 9 && ch.compare(1, 8, "position") == 0)
        t[ch[0] - 'X'] = v;  // the whole local translation: files that give every joint position channels repeat the offset there
      else
        local = local * geo::axis_rotation(ch[0], glm::radians(v));  // about the joint's own axes, in listed order
    }
    if (b.parent < 0) {
      R[j] = local;
      P[j] = t;
    } else {
      P[j] = P[b.parent] + R[b.parent] * t;
      R[j] = R[b.parent] * local;
    }
  }
  return P;
}

BvhMotion load_bvh(const std::string& path) {
  std::ifstream in(path);
  if (!in) VMP_FAIL(path + ": cannot open");
  return parse_bvh(in, path);
}

BvhMotion parse_bvh(std::istream& in, const std::string& path) {
  BvhMotion m;
  std::vector<int> stack;
  std::string line;
  int line_no = 0, pending = -1;
  auto fail = [&](const std::string& what) { VMP_FAIL(path + ":" + std::to_string(line_no) + ": " + what); };
  bool motion = false;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream s(line);
    std::string word;
    if (!(s >> word)) continue;
    if (!motion) {
      if (word == "HIERARCHY" || word == "{") {
        if (word == "{") {
          if (pending < 0) fail("'{' without a joint");
          stack.push_back(pending);
          pending = -1;
        }
      } else if (word == "ROOT" || word == "JOINT" || word == "End") {
        BvhJoint j;
        j.end_site = word == "End";
        s >> j.name;
        if (word != "ROOT" && stack.empty()) fail(word + " outside a joint");
        if (j.end_site) j.name = m.joints.at(stack.back()).name + "_end";
        j.parent = stack.empty() ? -1 : stack.back();
        pending = int(m.joints.size());
        m.joints.push_back(j);
      } else if (word == "OFFSET") {
        if (stack.empty()) fail("OFFSET outside a joint");
        auto& o = m.joints[stack.back()].offset;
        if (!(s >> o[0] >> o[1] >> o[2])) fail("OFFSET needs three numbers");
      } else if (word == "CHANNELS") {
        if (stack.empty()) fail("CHANNELS outside a joint");
        int n = -1;
        if (!(s >> n) || n < 0 || n > 6) fail("CHANNELS needs a count from 0 to 6");
        BvhJoint& j = m.joints[stack.back()];
        // A second CHANNELS line would leave first_channel pointing past the joint's own values.
        if (j.end_site) fail("an End Site has no channels");
        if (j.channels_declared) fail("a second CHANNELS line for joint " + j.name);
        j.channels_declared = true;
        j.first_channel = int(m.channels_per_frame);
        for (int i = 0; i < n; ++i) {
          std::string ch;
          if (!(s >> ch)) fail("fewer channel names than announced");
          if (ch.size() != 9 || (ch[0] < 'X' || ch[0] > 'Z') ||
              (ch.compare(1, 8, "position") != 0 && ch.compare(1, 8, "rotation") != 0))
            fail("unknown channel " + ch);
          j.channels.push_back(ch);
        }
        m.channels_per_frame += n;
      } else if (word == "}") {
        if (stack.empty()) fail("unbalanced '}'");
        stack.pop_back();
      } else if (word == "MOTION") {
        if (!stack.empty()) fail("MOTION inside the hierarchy");
        motion = true;
      } else {
        fail("unexpected '" + word + "'");
      }
      continue;
    }
    if (word == "Frames:") continue;
    if (word == "Frame") {
      std::string time;
      s >> time >> m.frame_time;
      continue;
    }
    std::vector<double> f;
    f.reserve(m.channels_per_frame);
    std::istringstream first(word);
    double v;
    if (!(first >> v) || !first.eof()) fail("expected a number, found '" + word + "'");
    f.push_back(v);
    while (s >> v) f.push_back(v);
    if (!s.eof()) fail("a frame value is not a number");
    if (f.size() != m.channels_per_frame)
      fail("frame has " + std::to_string(f.size()) + " values, the hierarchy has " + std::to_string(m.channels_per_frame) + " channels");
    m.frames.push_back(std::move(f));
  }
  if (m.joints.empty()) VMP_FAIL(path + ": no joints");
  if (m.frames.empty()) VMP_FAIL(path + ": no frames");
  return m;
}

}  // namespace vmp
