// SPDX-License-Identifier: MIT
#include "bench/model_weights.h"

#include <cmath>
#include <random>
#include <string>

namespace bench {

std::vector<float> random_model_weight(const engine::TensorDesc& d) {
  std::mt19937 rng(static_cast<uint32_t>(std::hash<std::string>()(d.name)));
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<float> v(d.elements());
  auto ends = [&](const std::string& s) {
    return d.name.size() >= s.size() && d.name.compare(d.name.size() - s.size(), std::string::npos, s) == 0;
  };
  if (d.shape.size() == 4) {  // conv [cout, cin, k, k]
    const float scale = std::sqrt(3.f / float(d.shape[1] * d.shape[2] * d.shape[3]));
    for (float& x : v) x = u(rng) * scale;
  } else if (d.shape.size() == 2 && ends(".weight")) {  // linear [out, in]
    const float scale = std::sqrt(3.f / float(d.shape[1]));
    for (float& x : v) x = u(rng) * scale;
  } else if (ends("running_var")) {
    for (float& x : v) x = 0.75f + 0.5f * std::fabs(u(rng));
  } else if (ends(".weight")) {  // batch-norm or layer-norm gain
    for (float& x : v) x = 0.8f + 0.2f * u(rng);
  } else {
    for (float& x : v) x = 0.05f * u(rng);
  }
  return v;
}

double graph_flops(const engine::Graph& g) {
  double f = 0;
  for (const auto& n : g.nodes()) {
    if (n.op == "linear") {
      const auto& x = g.desc(n.inputs[0]);
      const auto& y = g.desc(n.outputs[0]);
      f += 2.0 * x.rows() * x.last() * y.last();
    } else if (n.op == "conv2d") {
      const auto& w = g.desc(n.inputs[1]).shape;  // [cout, cin, k, k]
      const auto& y = g.desc(n.outputs[0]).shape;  // [N, Ho, Wo, cout]
      f += 2.0 * y[0] * y[1] * y[2] * w[0] * w[1] * w[2] * w[3];
    }
  }
  return f;
}

}  // namespace bench
