// SPDX-License-Identifier: MIT
// What the stage entries run on: deterministic random weights (vmp/model/random_weights.h) and the FLOPs
// of a graph's linear and convolution nodes.
#pragma once
#include <vector>

#include "engine/graph.h"
#include "vmp/model/random_weights.h"

namespace bench {

using vmp::random_model_weight;

// 2 x multiply-accumulates of every linear and conv2d node (attention and elementwise not counted).
double graph_flops(const engine::Graph& g);

}  // namespace bench
