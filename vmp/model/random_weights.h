// SPDX-License-Identifier: MIT
// Deterministic random-init weights of a trained model's scale, seeded by each tensor's name: what
// vmp_bench times (the timings do not depend on the values, but NaNs and denormals would skew them)
// and what the `vmp` tool runs when it is given no trained model (said plainly in its output).
#pragma once
#include <vector>

#include "engine/graph.h"

namespace vmp {

// He-scaled convolution and linear weights (the mapping network's stored as N(0,1)/lr-like, as
// vmp/reference/model.py's FullyConnected stores them), batch-norm statistics near identity (positive
// variances), norm gains near 1, small biases and embeddings; the camera head's bias is the mean
// camera [0.9, 0, 0] of docs/MODEL.md D8.
std::vector<float> random_model_weight(const engine::TensorDesc& d);

}  // namespace vmp
