# SPDX-License-Identifier: MIT
add_library(vmp_engine STATIC
  buffer.cpp
  caps.cpp
  device.cpp
  device_choice.cpp
  error.cpp
  executor.cpp
  graph.cpp
  instance.cpp
  log.cpp
  pipeline.cpp
  planner.cpp
  safetensors.cpp
  spirv_interface.cpp
  stream.cpp)
target_include_directories(vmp_engine PUBLIC "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>" "$<INSTALL_INTERFACE:include/vmp>")
target_link_libraries(vmp_engine PUBLIC Vulkan::Vulkan Threads::Threads PRIVATE nlohmann_json::nlohmann_json $<BUILD_INTERFACE:vmp_warnings>)
