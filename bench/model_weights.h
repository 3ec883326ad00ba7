// SPDX-License-Identifier: MIT
// What the stage entries run on: deterministic random weights of a trained model's scale (the
// timings do not depend on the values, but NaNs and denormals would skew them), and the FLOPs of a
// graph's linear and convolution nodes.
#pragma once
#include <vector>

#include "engine/graph.h"

namespace bench {

// Seeded by the tensor's name: He-scaled convolution and linear weights, batch-norm statistics
// near identity (positive variances), norm gains near 1, small biases and embeddings.
std::vector<float> random_model_weight(const engine::TensorDesc& d);

// 2 x multiply-accumulates of every linear and conv2d node (attention and elementwise not counted).
double graph_flops(const engine::Graph& g);

}  // namespace bench
