// SPDX-License-Identifier: MIT
// Loads a body model file and says what it holds, or why it cannot (exit 1).
#include <cstdio>

#include "engine/error.h"
#include "vmp/body/body_model.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s BODY.safetensors\n", argv[0]);
    return 2;
  }
  try {
    const vmp::BodyModel b = vmp::load_body_model(argv[1]);
    std::printf("%s: %u vertices, %u shape coefficients, %zu faces\n", argv[1], b.arrays.V, b.arrays.S, b.faces.size() / 3);
    return 0;
  } catch (const engine::Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
