# SPDX-License-Identifier: MIT
# The model: graph builders over the engine's builder API (no Vulkan types here).
find_package(ZLIB REQUIRED)
add_library(vmp_model STATIC amass_npz.cpp atomic_file.cpp body_model.cpp box_file.cpp bvh.cpp capture_video.cpp frame_source.cpp geometry.cpp hrnet.cpp
            model.cpp model_folder.cpp motion.cpp motion_file.cpp motion_tools.cpp npz.cpp person_track.cpp
            random_weights.cpp render.cpp retarget.cpp smpl_bvh.cpp synthetic_body.cpp transformer.cpp video.cpp
            metrics.cpp model_config.cpp motion_eval.cpp session.cpp synthetic_views.cpp windows.cpp)
target_link_libraries(vmp_model PUBLIC vmp_engine vmp_kernels ${OpenCV_LIBS}
                      PRIVATE ZLIB::ZLIB nlohmann_json::nlohmann_json $<BUILD_INTERFACE:vmp_warnings>)

configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/vmp/version.h @ONLY)
target_include_directories(vmp_model PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>)
set_source_files_properties(model_folder.cpp PROPERTIES COMPILE_DEFINITIONS VMP_SOURCE_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

# The `vmp` command.
add_executable(vmp cli/main.cpp cli/common.cpp cli/cmd_capture.cpp cli/cmd_motion.cpp cli/cmd_render.cpp cli/cmd_eval.cpp cli/cmd_synth.cpp)
target_link_libraries(vmp PRIVATE vmp_model ${OpenCV_LIBS} CLI11::CLI11 nlohmann_json::nlohmann_json vmp_warnings)

# The quick start's default input: the bundled walk drawn on the synthetic body (needs a Vulkan
# device at build time, lavapipe will do).
set(VMP_DEMO_CLIP ${PROJECT_BINARY_DIR}/share/vmp/walk.mp4)
add_custom_command(OUTPUT ${VMP_DEMO_CLIP}
                   COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/share/vmp
                   COMMAND vmp render ${CMAKE_CURRENT_SOURCE_DIR}/data/walk_131_01.npz -o ${VMP_DEMO_CLIP} --quiet
                   DEPENDS vmp ${CMAKE_CURRENT_SOURCE_DIR}/data/walk_131_01.npz
                   COMMENT "Rendering the bundled walk clip (share/vmp/walk.mp4)" VERBATIM)
add_custom_target(vmp_demo_clip ALL DEPENDS ${VMP_DEMO_CLIP})
