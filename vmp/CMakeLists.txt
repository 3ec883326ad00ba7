# SPDX-License-Identifier: MIT
# The model and the tools around it, one library per role folder, each linking only what it needs
# (docs/DEVELOPMENT.md's "Code map" draws the layers):
#   math    host 3-D math on GLM                              (GLM)
#   io      file formats: npz, BVH, boxes, atomic writes      (+ zlib; no Vulkan, no OpenCV)
#   body    SMPL-format body models                           (io)
#   motion  clips, retargeting, features, metrics, windows    (body, io, math; no Vulkan)
#   model   the networks as engine graphs, weights, prior use (engine, kernels, motion)
#   capture video in, people found, the capture pipeline      (model, OpenCV)
#   view    the viewer page: motions played in a browser      (motion; three.js from npm, inlined)
#   vmp.h   the embedding API (vmp.cpp)                       (capture, privately)
#   cli     the `vmp` command
find_package(ZLIB REQUIRED)
find_package(glm REQUIRED)

# vmp_library(<target> SOURCES ... [PUBLIC deps...] [PRIVATE deps...]): a role folder's library.
function(vmp_library target)
  cmake_parse_arguments(L "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(${target} STATIC ${L_SOURCES})
  target_include_directories(${target} PUBLIC "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>" "$<INSTALL_INTERFACE:include/vmp>")
  target_link_libraries(${target} PUBLIC ${L_PUBLIC} PRIVATE ${L_PRIVATE} $<BUILD_INTERFACE:vmp_warnings>)
endfunction()

configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/vmp/version.h @ONLY)
set(VMP_VERSION_INCLUDE_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)

add_subdirectory(math)
add_subdirectory(io)
add_subdirectory(body)
add_subdirectory(motion)
add_subdirectory(model)
add_subdirectory(landmarks)
add_subdirectory(capture)
add_subdirectory(view)

vmp_library(vmp_api SOURCES vmp.cpp PUBLIC vmp_io PRIVATE vmp_capture)
target_include_directories(vmp_api PUBLIC $<BUILD_INTERFACE:${VMP_VERSION_INCLUDE_DIR}>)

add_subdirectory(cli)
