// SPDX-License-Identifier: MIT
// The glTF export (vmp/motion/gltf.h) read back as a glTF reader would: the GLB container, the node
// tree against SMPL's parents, the skin's inverse bind matrices, the animation's key counts and
// duration, the mesh's attributes; and the joints a viewer poses from the file (forward kinematics
// over the nodes' rest translations and animated rotations) against the SMPL layer's CPU reference.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>
#include <sstream>

#include "body_reference.h"
#include "engine/error.h"
#include "vmp/body/synthetic_body.h"
#include "vmp/math/rotations.h"
#include "vmp/motion/clips.h"
#include "vmp/motion/gltf.h"

namespace {

using nlohmann::json;


struct Glb {
  json doc;
  std::string bin;

  // Accessor `index` as floats (float components only), with its count and component width.
  std::vector<float> floats(int index, size_t* count = nullptr) const {
    const json& a = doc["accessors"][index];
    EXPECT_EQ(a["componentType"], 5126);
    const json& v = doc["bufferViews"][a["bufferView"].get<int>()];
    static const std::map<std::string, size_t> width = {{"SCALAR", 1}, {"VEC3", 3}, {"VEC4", 4}, {"MAT4", 16}};
    const size_t n = a["count"].get<size_t>() * width.at(a["type"]);
    EXPECT_EQ(v["byteLength"].get<size_t>(), n * 4);
    std::vector<float> out(n);
    std::memcpy(out.data(), bin.data() + v["byteOffset"].get<size_t>(), n * 4);
    if (count) *count = a["count"];
    return out;
  }
};

Glb read_glb(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  const std::string file = s.str();
  uint32_t head[5];
  EXPECT_GE(file.size(), sizeof head);
  std::memcpy(head, file.data(), sizeof head);
  EXPECT_EQ(head[0], 0x46546C67u) << "magic 'glTF'";
  EXPECT_EQ(head[1], 2u) << "container version";
  EXPECT_EQ(head[2], file.size()) << "the header's length is the file's";
  EXPECT_EQ(head[4], 0x4E4F534Au) << "first chunk JSON";
  EXPECT_EQ(head[3] % 4, 0u);
  Glb g;
  g.doc = json::parse(file.substr(20, head[3]));
  uint32_t bin_head[2];
  std::memcpy(bin_head, file.data() + 20 + head[3], 8);
  EXPECT_EQ(bin_head[1], 0x004E4942u) << "second chunk BIN";
  g.bin = file.substr(28 + head[3], bin_head[0]);
  EXPECT_EQ(g.bin.size(), bin_head[0]);
  EXPECT_GE(g.bin.size(), g.doc["buffers"][0]["byteLength"].get<size_t>());
  return g;
}

class Gltf : public vmp_test::SyntheticWalkTest {
 protected:
  static std::string path() { return testing::TempDir() + "/walk.glb"; }
};

TEST_F(Gltf, NodeTreeSkinAndAnimationAreTheMotions) {
  const vmp::MotionClip& m = *walk_;
  const kernels::SmplArrays& a = body_->model.arrays;
  vmp::write_gltf(path(), m, body_->model);
  const Glb g = read_glb(path());
  EXPECT_EQ(g.doc["asset"]["version"], "2.0");

  // Nodes: the mesh, then one per joint, children exactly SMPL's kinematic tree.
  const json& nodes = g.doc["nodes"];
  ASSERT_EQ(nodes.size(), 25u);
  EXPECT_EQ(g.doc["scenes"][0]["nodes"], json({0, 1}));
  std::vector<int> parent_of(25, -1);
  for (int n = 0; n < 25; ++n)
    for (int c : nodes[n].value("children", json::array())) parent_of[c] = n;
  for (int j = 0; j < 24; ++j) EXPECT_EQ(parent_of[1 + j], a.parents[j] < 0 ? -1 : 1 + a.parents[j]) << "joint " << j;
  EXPECT_EQ(nodes[1]["name"], "pelvis");

  // The skin: 24 joints, inverse bind matrices = translation by minus the rest joint.
  const std::vector<float> J = vmp::rest_joints_of(body_->model, m.betas);
  const json& skin = g.doc["skins"][0];
  ASSERT_EQ(skin["joints"].size(), 24u);
  const std::vector<float> ibm = g.floats(skin["inverseBindMatrices"]);
  for (int j = 0; j < 24; ++j)
    for (int e = 0; e < 16; ++e) {
      const float want = e >= 12 && e < 15 ? -J[3 * j + (e - 12)] : (e % 5 == 0 ? 1.f : 0.f);
      ASSERT_NEAR(ibm[16 * j + e], want, 1e-6) << "joint " << j << " element " << e;
    }

  // The animation: 24 rotation channels and the root's translation, one key per frame.
  const json& anim = g.doc["animations"][0];
  ASSERT_EQ(anim["channels"].size(), 25u);
  ASSERT_EQ(anim["samplers"].size(), 25u);
  for (const json& s : anim["samplers"]) {
    size_t keys = 0, values = 0;
    g.floats(s["input"], &keys);
    g.floats(s["output"], &values);
    EXPECT_EQ(keys, m.frames);
    EXPECT_EQ(values, m.frames);
  }
  const json& input = g.doc["accessors"][anim["samplers"][0]["input"].get<int>()];
  EXPECT_NEAR(input["max"][0].get<double>(), (m.frames - 1) / m.fps, 1e-5) << "duration";

  // The mesh: every vertex and face, weights summing to one.
  const json& prim = g.doc["meshes"][0]["primitives"][0];
  EXPECT_EQ(g.doc["accessors"][prim["attributes"]["POSITION"].get<int>()]["count"], a.V);
  EXPECT_EQ(g.doc["accessors"][prim["indices"].get<int>()]["count"], body_->model.faces.size());
  const std::vector<float> w = g.floats(prim["attributes"]["WEIGHTS_0"]);
  for (size_t v = 0; v < a.V; ++v) ASSERT_NEAR(w[4 * v] + w[4 * v + 1] + w[4 * v + 2] + w[4 * v + 3], 1.f, 1e-5) << v;
}

TEST_F(Gltf, JointsPosedFromTheFileAreTheBodyLayers) {
  const vmp::MotionClip& m = *walk_;
  const kernels::SmplArrays& a = body_->model.arrays;
  vmp::write_gltf(path(), m, body_->model);
  const Glb g = read_glb(path());
  const json& anim = g.doc["animations"][0];
  std::vector<std::vector<float>> rotations(24);
  for (const json& c : anim["channels"])
    if (c["target"]["path"] == "rotation")
      rotations[c["target"]["node"].get<int>() - 1] = g.floats(anim["samplers"][c["sampler"].get<int>()]["output"]);
  const std::vector<float> root = g.floats(anim["samplers"][24]["output"]);

  // The reference: the SMPL layer's CPU version on the same frames.
  const uint32_t T = m.frames;
  const std::vector<float> joints = vmp_test::reference_joints(body_->model, m);

  double worst = 0;
  for (uint32_t t = 0; t < T; t += 7) {
    std::vector<glm::dmat4> global(24);
    for (int j = 0; j < 24; ++j) {
      const json& tr = g.doc["nodes"][1 + j]["translation"];
      glm::dvec3 offset(tr[0].get<double>(), tr[1].get<double>(), tr[2].get<double>());
      if (j == 0) offset = glm::dvec3(root[3 * t], root[3 * t + 1], root[3 * t + 2]);
      const float* q = &rotations[j][size_t(t) * 4];
      const glm::dmat4 local = glm::translate(glm::dmat4(1.0), offset) * glm::mat4_cast(glm::dquat(q[3], q[0], q[1], q[2]));
      global[j] = a.parents[j] < 0 ? local : global[a.parents[j]] * local;
      for (int k = 0; k < 3; ++k) worst = std::max(worst, std::fabs(global[j][3][k] - joints[size_t(t) * 72 + 3 * j + k]));
    }
  }
  EXPECT_LT(worst, 1e-5) << "metres between the file's joints and the body layer's";
}

TEST_F(Gltf, NoFramesOrNoFacesAreErrors) {
  vmp::MotionClip empty;
  EXPECT_THROW(vmp::write_gltf(path() + ".x.glb", empty, body_->model), engine::Error);
  vmp::BodyModel faceless = body_->model;
  faceless.faces.clear();
  EXPECT_THROW(vmp::write_gltf(path() + ".y.glb", *walk_, faceless), engine::Error);
  EXPECT_FALSE(std::filesystem::exists(path() + ".x.glb"));
}

}  // namespace
