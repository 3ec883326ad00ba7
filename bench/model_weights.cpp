// SPDX-License-Identifier: MIT
#include "bench/model_weights.h"

namespace bench {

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
    } else if (n.op == "depthwise_conv2d") {
      const auto& w = g.desc(n.inputs[1]).shape;  // [k, k, c]
      const auto& y = g.desc(n.outputs[0]).shape;  // [N, Ho, Wo, c]
      f += 2.0 * y[0] * y[1] * y[2] * w[0] * w[1] * w[2];
    }
  }
  return f;
}

}  // namespace bench
