// SPDX-License-Identifier: MIT
#include "vmp/io/asf_amc.h"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "engine/error.h"

namespace vmp {
namespace {

// Lines with '#' comments cut, each with its 1-based number, blank ones skipped. Blank means only the
// characters `>>` skips (a line of a lone \v or \f too), so every line returned has a first word.
class Lines {
 public:
  Lines(std::istream& in, std::string what) : in_(in), what_(std::move(what)) {}
  bool next(std::string& line) {
    while (std::getline(in_, line)) {
      ++number_;
      if (line.size() > 100000) fail("a line of over 100000 characters");
      const size_t hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      if (line.find_first_not_of(" \t\r\n\v\f") != std::string::npos) return true;
    }
    return false;
  }
  [[noreturn]] void fail(const std::string& message) const {
    VMP_FAIL(what_ + ":" + std::to_string(number_) + ": " + message);
  }
  double number(std::istringstream& s, const char* what) const {
    std::string word;
    if (!(s >> word)) fail(std::string("expected ") + what);
    char* end = nullptr;
    const double v = std::strtod(word.c_str(), &end);
    if (end == word.c_str() || *end != '\0' || !std::isfinite(v)) fail(std::string("expected ") + what + ", found '" + word + "'");
    return v;
  }

 private:
  std::istream& in_;
  std::string what_;
  size_t number_ = 0;
};

std::string first_word(const std::string& line) {
  std::istringstream s(line);
  std::string w;
  s >> w;
  return w;
}

void read_axis(Lines& lines, std::istringstream& s, geo::Vec& axis, std::string& order) {
  for (int k = 0; k < 3; ++k) axis[k] = lines.number(s, "an axis angle");
  if (!(s >> order)) order = "XYZ";
  if (order.size() != 3 || order.find_first_not_of("XYZ") != std::string::npos || order[0] == order[1] ||
      order[1] == order[2] || order[0] == order[2])
    lines.fail("an axis order is three different letters of X, Y, Z, not '" + order + "'");
}

}  // namespace

int AsfSkeleton::find(const std::string& name) const {
  for (size_t i = 0; i < bones.size(); ++i)
    if (bones[i].name == name) return int(i);
  return -1;
}

AsfSkeleton parse_asf(std::istream& in, const std::string& what) {
  Lines lines(in, what);
  AsfSkeleton sk;
  std::string line, section;
  std::vector<AsfBone> bones;
  std::map<std::string, std::vector<std::string>> children;
  bool in_bone = false, hierarchy_open = false, had_root = false, had_bones = false, had_hierarchy = false;
  AsfBone bone;
  while (lines.next(line)) {
    std::istringstream s(line);
    std::string key;
    s >> key;
    if (key[0] == ':') {
      if (in_bone) lines.fail("a section starts inside a bone's begin ... end");
      section = key;
      if (key == ":root") had_root = true;
      if (key == ":bonedata") had_bones = true;
      if (key == ":hierarchy") had_hierarchy = true;
      continue;
    }
    if (section == ":units") {
      if (key == "length") {
        sk.length_unit = lines.number(s, "the length unit");
        if (!(sk.length_unit > 0)) lines.fail("the length unit must be positive");
      } else if (key == "angle") {
        std::string a;
        s >> a;
        if (a != "deg" && a != "rad") lines.fail("angle is deg or rad, not '" + a + "'");
        sk.degrees = a == "deg";
      }
    } else if (section == ":root") {
      if (key == "order") {
        std::string w;
        while (s >> w) {
          for (char& c : w) c = char(std::toupper(static_cast<unsigned char>(c)));
          if (w != "TX" && w != "TY" && w != "TZ" && w != "RX" && w != "RY" && w != "RZ")
            lines.fail("the root's order takes TX TY TZ RX RY RZ, not '" + w + "'");
          for (const std::string& seen : sk.root_order)
            if (seen == w) lines.fail("the root's order names " + w + " twice");
          sk.root_order.push_back(w);
        }
      } else if (key == "axis") {
        std::string order;
        s >> order;
        if (order.size() != 3 || order.find_first_not_of("XYZ") != std::string::npos || order[0] == order[1] ||
            order[1] == order[2] || order[0] == order[2])
          lines.fail("the root's axis is an order like XYZ, not '" + order + "'");
        sk.root_axis_order = order;
      } else if (key == "orientation") {
        for (int k = 0; k < 3; ++k) sk.root_axis[k] = lines.number(s, "an orientation angle");
      }
    } else if (section == ":bonedata") {
      if (key == "begin") {
        if (in_bone) lines.fail("begin inside a bone");
        in_bone = true;
        bone = AsfBone{};
      } else if (key == "end") {
        if (!in_bone) lines.fail("end outside a bone");
        if (bone.name.empty()) lines.fail("a bone without a name");
        if (bone.name == "root") lines.fail("a bone may not be called root");
        for (const AsfBone& b : bones)
          if (b.name == bone.name) lines.fail("a second bone called " + bone.name);
        const double n = glm::length(bone.direction);
        if (!(n > 1e-9)) lines.fail("bone " + bone.name + " has no direction");
        bone.direction /= n;
        bones.push_back(bone);
        in_bone = false;
      } else if (!in_bone) {
        lines.fail("'" + key + "' outside a bone's begin ... end");
      } else if (key == "name") {
        s >> bone.name;
      } else if (key == "direction") {
        for (int k = 0; k < 3; ++k) bone.direction[k] = lines.number(s, "a direction component");
      } else if (key == "length") {
        bone.length = lines.number(s, "a length");
        if (bone.length < 0) lines.fail("a negative bone length");
      } else if (key == "axis") {
        read_axis(lines, s, bone.axis, bone.axis_order);
      } else if (key == "dof") {
        std::string d;
        while (s >> d) {
          if (d != "rx" && d != "ry" && d != "rz")
            lines.fail("dof '" + d + "' is not supported (vmp reads rotations: rx, ry, rz)");
          for (char c : bone.dofs)
            if (c == d[1]) lines.fail("dof " + d + " twice");
          bone.dofs.push_back(d[1]);
        }
      }  // id, limits (and their continuation lines), bodymass, cofmass: not needed
    } else if (section == ":hierarchy") {
      if (key == "begin") {
        hierarchy_open = true;
      } else if (key == "end") {
        hierarchy_open = false;
      } else if (hierarchy_open) {
        std::string child;
        while (s >> child) children[key].push_back(child);
      }
    }
  }
  if (in_bone) lines.fail("the file ends inside a bone");
  if (!had_root || !had_bones || !had_hierarchy) VMP_FAIL(what + ": an ASF skeleton needs :root, :bonedata and :hierarchy");
  if (sk.root_order.empty()) VMP_FAIL(what + ": the root has no order (e.g. TX TY TZ RX RY RZ)");
  // Bones in hierarchy order from the root, parents first; every bone placed once.
  std::vector<std::pair<std::string, int>> queue = {{"root", -1}};
  std::vector<bool> placed(bones.size(), false);
  for (size_t q = 0; q < queue.size(); ++q) {
    const auto [name, index] = queue[q];
    for (const std::string& c : children[name]) {
      int found = -1;
      for (size_t b = 0; b < bones.size(); ++b)
        if (bones[b].name == c) found = int(b);
      if (found < 0) VMP_FAIL(what + ": the hierarchy names " + c + ", which is no bone");
      if (placed[found]) VMP_FAIL(what + ": the hierarchy places " + c + " twice");
      placed[found] = true;
      AsfBone b = bones[found];
      b.parent = index;
      sk.bones.push_back(b);
      queue.push_back({c, int(sk.bones.size()) - 1});
    }
  }
  for (size_t b = 0; b < bones.size(); ++b)
    if (!placed[b]) VMP_FAIL(what + ": bone " + bones[b].name + " is not in the hierarchy under root");
  return sk;
}

AsfSkeleton load_asf(const std::string& path) {
  std::ifstream in(path);
  if (!in) VMP_FAIL("cannot open the ASF skeleton '" + path + "'");
  return parse_asf(in, path);
}

AmcMotion parse_amc(std::istream& in, const AsfSkeleton& sk, const std::string& what) {
  Lines lines(in, what);
  std::vector<size_t> first(sk.bones.size() + 1, 0);  // each bone's first value in a frame's row
  for (size_t b = 0; b < sk.bones.size(); ++b) first[b + 1] = first[b] + sk.bones[b].dofs.size();
  AmcMotion m;
  std::vector<bool> seen;
  size_t seen_root = 0;
  auto close_frame = [&] {
    if (m.root.empty()) return;
    if (!seen_root) lines.fail("frame " + std::to_string(m.frames()) + " gives no root");
    for (size_t b = 0; b < sk.bones.size(); ++b)
      if (!sk.bones[b].dofs.empty() && !seen[b])
        lines.fail("frame " + std::to_string(m.frames()) + " gives no values for bone " + sk.bones[b].name);
  };
  std::string line;
  while (lines.next(line)) {
    const std::string key = first_word(line);
    if (key[0] == ':') continue;  // :FULLY-SPECIFIED, :DEGREES
    if (key.find_first_not_of("0123456789") == std::string::npos) {
      close_frame();
      if (std::stoull(key.substr(0, 18)) != m.frames() + 1)
        lines.fail("frame " + key + " where frame " + std::to_string(m.frames() + 1) + " was due");
      if (m.frames() >= 10000000) lines.fail("more than 10 million frames");
      m.root.emplace_back(sk.root_order.size(), 0.0);
      m.bones.emplace_back(first.back(), 0.0);
      seen.assign(sk.bones.size(), false);
      seen_root = 0;
      continue;
    }
    if (m.root.empty()) lines.fail("'" + key + "' before the first frame number");
    std::istringstream s(line);
    std::string name;
    s >> name;
    std::vector<double>* row;
    size_t count, at;
    if (name == "root") {
      if (seen_root++) lines.fail("the root twice in one frame");
      row = &m.root.back(), count = sk.root_order.size(), at = 0;
    } else {
      const int b = sk.find(name);
      if (b < 0) lines.fail("'" + name + "' is no bone of the skeleton");
      if (seen[b]) lines.fail("bone " + name + " twice in one frame");
      seen[b] = true;
      row = &m.bones.back(), count = sk.bones[b].dofs.size(), at = first[b];
    }
    for (size_t k = 0; k < count; ++k) (*row)[at + k] = lines.number(s, ("a value for " + name).c_str());
    std::string extra;
    if (s >> extra) lines.fail(name + " has more values than its " + std::to_string(count) + " degrees of freedom");
  }
  close_frame();
  if (m.root.empty()) VMP_FAIL(what + ": the motion has no frames");
  return m;
}

AmcMotion load_amc(const std::string& path, const AsfSkeleton& skeleton) {
  std::ifstream in(path);
  if (!in) VMP_FAIL("cannot open the AMC motion '" + path + "'");
  return parse_amc(in, skeleton, path);
}

}  // namespace vmp
