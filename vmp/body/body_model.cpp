// SPDX-License-Identifier: MIT
#include "vmp/body/body_model.h"

#include <cmath>
#include <memory>

#include "engine/error.h"
#include "engine/safetensors.h"
#include "vmp/io/npz.h"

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

namespace {

// The two containers body models come in, behind one interface.
struct Arrays {
  const NpzFile* npz = nullptr;
  const engine::SafetensorsFile* st = nullptr;
  bool has(const std::string& n) const { return npz ? npz->has(n) : st->has(n); }
  std::vector<uint64_t> shape(const std::string& n) const { return npz ? npz->get(n).shape : st->info(n).shape; }
  std::vector<float> floats(const std::string& n) const { return npz ? npz->floats(n) : st->read_f32(n); }
  std::vector<int64_t> ints(const std::string& n) const { return npz ? npz->ints(n) : st->read_int(n); }
};

std::string shape_text(const std::vector<uint64_t>& s) {
  std::string t = "[";
  for (size_t i = 0; i < s.size(); ++i) t += (i ? ", " : "") + std::to_string(s[i]);
  return t + "]";
}

BodyModel body_model_from(const Arrays& file, const std::string& path) {
  BodyModel b;
  b.source = path;
  auto& a = b.arrays;
  auto need = [&](const std::string& name) {
    if (!file.has(name)) VMP_FAIL(path + ": tensor '" + name + "' is missing");
    return file.shape(name);
  };
  auto expect = [&](const std::string& name, const std::vector<uint64_t>& want) {
    const auto got = need(name);
    if (got != want)
      VMP_FAIL(path + ": tensor '" + name + "' has shape " + shape_text(got) + ", expected " + shape_text(want));
  };
  const auto vt = need("v_template");
  if (vt.size() != 2 || vt[1] != 3) VMP_FAIL(path + ": v_template must be [V, 3]");
  a.V = static_cast<uint32_t>(vt[0]);
  const auto sd = need("shapedirs");
  if (sd.size() != 3 || sd[0] != a.V || sd[1] != 3)
    VMP_FAIL(path + ": shapedirs must be [V, 3, S] with V = " + std::to_string(a.V));
  a.S = static_cast<uint32_t>(sd[2]);
  expect("posedirs", {a.V, 3, 207});
  expect("J_regressor", {kernels::kSmplJoints, a.V});
  expect("weights", {a.V, kernels::kSmplJoints});
  a.v_template = file.floats("v_template");
  a.shapedirs = file.floats("shapedirs");
  a.posedirs = file.floats("posedirs");
  a.J_regressor = file.floats("J_regressor");
  a.weights = file.floats("weights");
  std::vector<int64_t> parents;
  if (file.has("kintree_table")) {
    expect("kintree_table", {2, kernels::kSmplJoints});
    const auto k = file.ints("kintree_table");
    parents.assign(k.begin(), k.begin() + kernels::kSmplJoints);
    if (parents[0] == 4294967295LL) parents[0] = -1;  // the root's parent as SMPL stores it (uint32 -1)
  } else if (file.has("parents")) {
    expect("parents", {kernels::kSmplJoints});
    parents = file.ints("parents");
  } else {
    VMP_FAIL(path + ": neither kintree_table nor parents is present");
  }
  a.parents.assign(parents.begin(), parents.end());
  if (file.has("f")) {
    const auto fs = file.shape("f");
    if (fs.size() != 2 || fs[1] != 3) VMP_FAIL(path + ": f must be [F, 3]");
    const auto f = file.ints("f");
    b.faces.assign(f.begin(), f.end());
  }
  validate(b);
  return b;
}

}  // namespace

BodyModel load_body_model(const std::string& path) {
  if (path.size() > 4 && path.compare(path.size() - 4, 4, ".npz") == 0) return body_model_from_npz(NpzFile(path), path);
  const engine::SafetensorsFile st(path);
  return body_model_from(Arrays{nullptr, &st}, path);
}

BodyModel body_model_from_npz(const NpzFile& f, const std::string& what) { return body_model_from(Arrays{&f, nullptr}, what); }

}  // namespace vmp
