// SPDX-License-Identifier: MIT
#include "vmp/model/random_weights.h"

#include <cmath>
#include <random>
#include <string>

namespace vmp {

std::vector<float> random_model_weight(const engine::TensorDesc& d) {
  // FNV-1a of the name: the same values on every platform (std::hash is not specified).
  uint32_t seed = 2166136261u;
  for (unsigned char c : d.name) seed = (seed ^ c) * 16777619u;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<float> v(d.elements());
  auto ends = [&](const std::string& s) {
    return d.name.size() >= s.size() && d.name.compare(d.name.size() - s.size(), std::string::npos, s) == 0;
  };
  if (d.shape.size() == 4) {  // conv [cout, cin, k, k]
    const float scale = std::sqrt(3.f / float(d.shape[1] * d.shape[2] * d.shape[3]));
    for (float& x : v) x = u(rng) * scale;
  } else if (d.shape.size() == 2 && ends(".weight") && d.name.find("mapping.fc") != std::string::npos) {
    for (float& x : v) x = u(rng) * std::sqrt(3.f) / 0.01f;  // used as W * lr / sqrt(in), lr = 0.01
  } else if (d.shape.size() == 2 && ends(".weight")) {  // linear [out, in]
    const float scale = std::sqrt(3.f / float(d.shape[1]));
    for (float& x : v) x = u(rng) * scale;
  } else if (d.name == "cam.bias" && v.size() == 3) {  // the mean weak-perspective camera [s, cx, cy] (D8)
    v = {0.9f, 0.f, 0.f};
  } else if (d.name == "orient.bias" && v.size() == 6) {  // the frontal camera rotation (docs/MODEL.md D11)
    v = {1.f, 0.f, 0.f, 0.f, -1.f, 0.f};
  } else if (ends("running_var")) {
    for (float& x : v) x = 0.75f + 0.5f * std::fabs(u(rng));
  } else if (ends(".weight")) {  // batch-norm or layer-norm gain
    for (float& x : v) x = 0.8f + 0.2f * u(rng);
  } else {
    for (float& x : v) x = 0.05f * u(rng);
  }
  return v;
}

}  // namespace vmp
