# SPDX-License-Identifier: MIT
# vmp_base: the engine's Vulkan-free part (errors, logging, safetensors), all the file readers in
# vmp/io and their fuzzers need. vmp_engine: the Vulkan runtime (device, buffers, pipelines, streams,
# graphs and their executor).
add_library(vmp_base STATIC
  error.cpp
  log.cpp
  safetensors.cpp)
target_include_directories(vmp_base PUBLIC "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>" "$<INSTALL_INTERFACE:include/vmp>")
target_link_libraries(vmp_base PRIVATE nlohmann_json::nlohmann_json $<BUILD_INTERFACE:vmp_warnings>)

add_library(vmp_engine STATIC
  buffer.cpp
  caps.cpp
  device.cpp
  device_choice.cpp
  driver_knobs.cpp
  executor.cpp
  graph.cpp
  instance.cpp
  pipeline.cpp
  planner.cpp
  spirv_interface.cpp
  stream.cpp
  vk_check.cpp)
target_link_libraries(vmp_engine PUBLIC vmp_base Vulkan::Vulkan Threads::Threads PRIVATE nlohmann_json::nlohmann_json $<BUILD_INTERFACE:vmp_warnings>)
