// SPDX-License-Identifier: MIT
#include "vmp/motion/gltf.h"

#include <algorithm>
#include <cstring>
#include <nlohmann/json.hpp>

#include "engine/error.h"
#include "vmp/io/atomic_file.h"
#include "vmp/math/geometry.h"
#include "vmp/motion/skinned_motion.h"
#include "vmp/motion/smpl_bvh.h"
#include "vmp/version.h"

namespace vmp {
namespace {

using nlohmann::json;

// glTF's enums (the specification's numbers).
constexpr int kFloat = 5126, kUnsignedInt = 5125, kUnsignedByte = 5121;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

// The binary chunk and the bufferViews and accessors that point into it.
class Glb {
 public:
  // Appends `bytes` (4-byte aligned, as vertex attributes must be) as a new bufferView.
  int view(const void* data, size_t bytes, int target = 0) {
    bin_.resize((bin_.size() + 3) / 4 * 4, '\0');
    json v = {{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", bytes}};
    if (target) v["target"] = target;
    bin_.append(static_cast<const char*>(data), bytes);
    views_.push_back(v);
    return int(views_.size()) - 1;
  }
  int accessor(int view, int component, size_t count, const char* type, json min = nullptr, json max = nullptr) {
    json a = {{"bufferView", view}, {"componentType", component}, {"count", count}, {"type", type}};
    if (!min.is_null()) a["min"] = std::move(min), a["max"] = std::move(max);
    accessors_.push_back(a);
    return int(accessors_.size()) - 1;
  }
  // Floats with `width` components each, with the per-component min and max glTF asks of positions
  // and animation inputs.
  int floats(const std::vector<float>& v, size_t width, const char* type, int target = 0, bool bounds = false) {
    json mn = nullptr, mx = nullptr;
    if (bounds) {
      mn = json::array(), mx = json::array();
      for (size_t c = 0; c < width; ++c) {
        float lo = v[c], hi = v[c];
        for (size_t i = c; i < v.size(); i += width) lo = std::min(lo, v[i]), hi = std::max(hi, v[i]);
        mn.push_back(lo), mx.push_back(hi);
      }
    }
    return accessor(view(v.data(), v.size() * 4, target), kFloat, v.size() / width, type, mn, mx);
  }

  std::string file(json document) const {
    document["buffers"] = json::array({{{"byteLength", bin_.size()}}});
    document["bufferViews"] = views_;
    document["accessors"] = accessors_;
    std::string text = document.dump();
    text.resize((text.size() + 3) / 4 * 4, ' ');
    std::string bin = bin_;
    bin.resize((bin.size() + 3) / 4 * 4, '\0');
    std::string out;
    const auto u32 = [&](uint32_t x) { out.append(reinterpret_cast<const char*>(&x), 4); };
    u32(0x46546C67);  // "glTF"
    u32(2);
    u32(uint32_t(12 + 8 + text.size() + 8 + bin.size()));
    u32(uint32_t(text.size()));
    u32(0x4E4F534A);  // "JSON"
    out += text;
    u32(uint32_t(bin.size()));
    u32(0x004E4942);  // "BIN\0"
    out += bin;
    return out;
  }

 private:
  std::string bin_;
  json views_ = json::array(), accessors_ = json::array();
};

// Area-weighted vertex normals; a vertex no face uses gets +y.
std::vector<float> vertex_normals(const std::vector<float>& p, const std::vector<uint32_t>& faces) {
  std::vector<geo::Vec> n(p.size() / 3, geo::Vec(0));
  for (size_t f = 0; f + 2 < faces.size(); f += 3) {
    const geo::Vec a = geo::vec3(&p[3 * faces[f]]), b = geo::vec3(&p[3 * faces[f + 1]]), c = geo::vec3(&p[3 * faces[f + 2]]);
    const geo::Vec w = glm::cross(b - a, c - a);
    for (int k = 0; k < 3; ++k) n[faces[f + k]] += w;
  }
  std::vector<float> out(p.size());
  for (size_t v = 0; v < n.size(); ++v) {
    const geo::Vec u = glm::length(n[v]) > 1e-20 ? glm::normalize(n[v]) : geo::Vec(0, 1, 0);
    for (int k = 0; k < 3; ++k) out[3 * v + k] = float(u[k]);
  }
  return out;
}

}  // namespace

void write_gltf(const std::string& path, const MotionClip& m, const BodyModel& body) {
  const auto& a = body.arrays;
  if (m.frames == 0 || m.poses.size() != size_t(m.frames) * 72 || m.trans.size() != size_t(m.frames) * 3)
    VMP_FAIL("write_gltf: the motion has no frames");
  if (body.faces.empty()) VMP_FAIL("write_gltf: the body model has no faces to make a mesh of");
  if (m.fps <= 0) VMP_FAIL("write_gltf: the motion has no frame rate");
  const uint32_t V = a.V, T = m.frames;
  Glb glb;

  // The mesh in the motion's rest shape, with each vertex's four strongest joints.
  const SkinnedMesh mesh = skinned_mesh(body, m.betas);
  const std::vector<float>& positions = mesh.positions;
  json attributes = {
      {"POSITION", glb.floats(positions, 3, "VEC3", kArrayBuffer, true)},
      {"NORMAL", glb.floats(vertex_normals(positions, body.faces), 3, "VEC3", kArrayBuffer)},
      {"JOINTS_0", glb.accessor(glb.view(mesh.joints.data(), mesh.joints.size(), kArrayBuffer), kUnsignedByte, V, "VEC4")},
      {"WEIGHTS_0", glb.floats(mesh.weights, 4, "VEC4", kArrayBuffer)}};
  const int indices = glb.accessor(glb.view(body.faces.data(), body.faces.size() * 4, kElementArrayBuffer), kUnsignedInt,
                                   body.faces.size(), "SCALAR");

  // The skeleton: node 1 + j is joint j, at its rest offset from its parent, unrotated at rest; so
  // each joint's inverse bind matrix is the translation by minus its rest position.
  const std::vector<float>& J = mesh.rest_joints;
  const auto& names = smpl_joint_names();
  json nodes = json::array();
  nodes.push_back({{"name", "body"}, {"mesh", 0}, {"skin", 0}});
  std::vector<float> inverse_bind(24 * 16, 0.f);
  for (int j = 0; j < 24; ++j) {
    const int p = a.parents[j];
    json node = {{"name", names[j]},
                 {"translation", p < 0 ? json{J[0], J[1], J[2]}
                                       : json{J[3 * j] - J[3 * p], J[3 * j + 1] - J[3 * p + 1], J[3 * j + 2] - J[3 * p + 2]}}};
    json children = json::array();
    for (int c = j + 1; c < 24; ++c)
      if (a.parents[c] == j) children.push_back(1 + c);
    if (!children.empty()) node["children"] = children;
    nodes.push_back(node);
    float* ib = &inverse_bind[16 * j];  // column-major
    ib[0] = ib[5] = ib[10] = ib[15] = 1.f;
    for (int k = 0; k < 3; ++k) ib[12 + k] = -J[3 * j + k];
  }
  json joint_nodes = json::array();
  for (int j = 0; j < 24; ++j) joint_nodes.push_back(1 + j);
  const int ibm = glb.floats(inverse_bind, 16, "MAT4");

  // The animation: one key per frame (quaternions on one hemisphere frame to frame, so that
  // interpolating between keys takes the short way round).
  std::vector<float> times(T);
  for (uint32_t t = 0; t < T; ++t) times[t] = float(t / m.fps);
  const int input = glb.floats(times, 1, "SCALAR", 0, true);
  const std::vector<float> rotations = joint_quaternions(m);
  json samplers = json::array(), channels = json::array();
  for (int j = 0; j < 24; ++j) {
    std::vector<float> q(size_t(T) * 4);
    for (uint32_t t = 0; t < T; ++t) std::copy_n(&rotations[(size_t(t) * 24 + j) * 4], 4, &q[size_t(t) * 4]);
    samplers.push_back({{"input", input}, {"output", glb.floats(q, 4, "VEC4")}, {"interpolation", "LINEAR"}});
    channels.push_back({{"sampler", j}, {"target", {{"node", 1 + j}, {"path", "rotation"}}}});
  }
  samplers.push_back({{"input", input}, {"output", glb.floats(root_path(m, J), 3, "VEC3")}, {"interpolation", "LINEAR"}});
  channels.push_back({{"sampler", 24}, {"target", {{"node", 1}, {"path", "translation"}}}});

  const json document = {
      {"asset", {{"version", "2.0"}, {"generator", std::string("vmp ") + VMP_VERSION_STRING}}},
      {"scene", 0},
      {"scenes", json::array({{{"name", "vmp motion"}, {"nodes", {0, 1}}}})},
      {"nodes", nodes},
      {"meshes", json::array({{{"name", "body"},
                               {"primitives", json::array({{{"attributes", attributes}, {"indices", indices}, {"mode", 4}}})}}})},
      {"skins", json::array({{{"name", "smpl"}, {"joints", joint_nodes}, {"skeleton", 1}, {"inverseBindMatrices", ibm}}})},
      {"animations", json::array({{{"name", "motion"}, {"samplers", samplers}, {"channels", channels}}})}};
  write_file_atomically(path, glb.file(document));
}

}  // namespace vmp
