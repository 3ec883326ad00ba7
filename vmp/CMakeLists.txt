# SPDX-License-Identifier: MIT
# The model: graph builders over the engine's builder API (no Vulkan types here).
add_library(vmp_model STATIC body_model.cpp hrnet.cpp transformer.cpp)
target_link_libraries(vmp_model PUBLIC vmp_engine vmp_kernels PRIVATE vmp_warnings)
