# SPDX-License-Identifier: MIT
# SMPL-format body models: read and checked from safetensors or .npz, and the built-in synthetic body.
vmp_library(vmp_body SOURCES body_model.cpp synthetic_body.cpp PUBLIC vmp_base vmp_io PRIVATE glm::glm)
