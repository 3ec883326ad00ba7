// SPDX-License-Identifier: MIT
#include "vmp/body_model.h"

#include <cmath>

#include "engine/error.h"
#include "engine/safetensors.h"

namespace vmp {
namespace {

void finite(const std::string& src, const char* name, const std::vector<float>& v) {
  for (size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) VMP_FAIL(src + ": " + name + " holds NaN or Inf (element " + std::to_string(i) + ")");
}

}  // namespace

void validate(const BodyModel& b) {
  const auto& a = b.arrays;
  const std::string& src = b.source;
  const uint32_t V = a.V, J = kernels::kSmplJoints;
  auto size_is = [&](const char* name, size_t got, size_t want) {
    if (got != want)
      VMP_FAIL(src + ": " + name + " holds " + std::to_string(got) + " values, expected " + std::to_string(want));
  };
  size_is("v_template", a.v_template.size(), size_t(V) * 3);
  size_is("shapedirs", a.shapedirs.size(), size_t(V) * 3 * a.S);
  size_is("posedirs", a.posedirs.size(), size_t(V) * 3 * 207);
  size_is("J_regressor", a.J_regressor.size(), size_t(J) * V);
  size_is("weights", a.weights.size(), size_t(V) * J);
  size_is("parents", a.parents.size(), J);
  if (a.S == 0) VMP_FAIL(src + ": shapedirs has no shape coefficients");
  finite(src, "v_template", a.v_template);
  finite(src, "shapedirs", a.shapedirs);
  finite(src, "posedirs", a.posedirs);
  finite(src, "J_regressor", a.J_regressor);
  finite(src, "weights", a.weights);
  if (a.parents[0] != -1) VMP_FAIL(src + ": kintree_table: joint 0 must be the root");
  for (uint32_t i = 1; i < J; ++i)
    if (a.parents[i] < 0 || a.parents[i] >= int32_t(i))
      VMP_FAIL(src + ": kintree_table: parent of joint " + std::to_string(i) + " is " + std::to_string(a.parents[i]) +
               "; parents must come before their children");
  for (uint32_t v = 0; v < V; ++v) {
    double s = 0;
    for (uint32_t j = 0; j < J; ++j) s += a.weights[size_t(v) * J + j];
    if (std::fabs(s - 1.0) > 1e-3)
      VMP_FAIL(src + ": weights row " + std::to_string(v) + " sums to " + std::to_string(s) + ", not 1");
  }
  for (uint32_t f : b.faces)
    if (f >= V) VMP_FAIL(src + ": f refers to vertex " + std::to_string(f) + " of " + std::to_string(V));
}

BodyModel load_body_model(const std::string& path) {
  engine::SafetensorsFile file(path);
  BodyModel b;
  b.source = path;
  auto& a = b.arrays;
  const engine::TensorInfo& vt = file.info("v_template");
  if (vt.shape.size() != 2 || vt.shape[1] != 3) VMP_FAIL(path + ": v_template must be [V, 3]");
  a.V = static_cast<uint32_t>(vt.shape[0]);
  const engine::TensorInfo& sd = file.info("shapedirs");
  if (sd.shape.size() != 3 || sd.shape[0] != a.V || sd.shape[1] != 3)
    VMP_FAIL(path + ": shapedirs must be [V, 3, S] with V = " + std::to_string(a.V));
  a.S = static_cast<uint32_t>(sd.shape[2]);
  file.expect("posedirs", {a.V, 3, 207});
  file.expect("J_regressor", {kernels::kSmplJoints, a.V});
  file.expect("weights", {a.V, kernels::kSmplJoints});
  a.v_template = file.read_f32("v_template");
  a.shapedirs = file.read_f32("shapedirs");
  a.posedirs = file.read_f32("posedirs");
  a.J_regressor = file.read_f32("J_regressor");
  a.weights = file.read_f32("weights");
  std::vector<int64_t> parents;
  if (file.has("kintree_table")) {
    file.expect("kintree_table", {2, kernels::kSmplJoints});
    const auto k = file.read_int("kintree_table");
    parents.assign(k.begin(), k.begin() + kernels::kSmplJoints);
    if (parents[0] == 4294967295LL) parents[0] = -1;  // the root's parent as SMPL stores it (uint32 -1)
  } else if (file.has("parents")) {
    file.expect("parents", {kernels::kSmplJoints});
    parents = file.read_int("parents");
  } else {
    VMP_FAIL(path + ": neither kintree_table nor parents is present");
  }
  a.parents.assign(parents.begin(), parents.end());
  if (file.has("f")) {
    const auto f = file.read_int("f");
    if (file.info("f").shape.size() != 2 || file.info("f").shape[1] != 3) VMP_FAIL(path + ": f must be [F, 3]");
    b.faces.assign(f.begin(), f.end());
  }
  validate(b);
  return b;
}

}  // namespace vmp
