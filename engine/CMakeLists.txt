# SPDX-License-Identifier: MIT
add_library(vmp_engine STATIC
  buffer.cpp
  device.cpp
  error.cpp
  log.cpp
  pipeline.cpp
  stream.cpp)
target_include_directories(vmp_engine PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(vmp_engine PUBLIC Vulkan::Vulkan Threads::Threads PRIVATE vmp_warnings)
