# SPDX-License-Identifier: MIT
# The `vmp` command.
add_executable(vmp main.cpp common.cpp cmd_capture.cpp cmd_capture_live.cpp cmd_motion.cpp cmd_render.cpp cmd_eval.cpp cmd_synth.cpp child_jobs.cpp cmd_view.cpp cmd_dataset.cpp cmd_plot.cpp cmd_tflite.cpp cmd_landmarks.cpp cmd_frames.cpp)
target_link_libraries(vmp PRIVATE vmp_capture vmp_view vmp_plot vmp_tflite vmp_landmarks CLI11::CLI11 nlohmann_json::nlohmann_json vmp_warnings)
# build/vmp/vmp, where the README, the quick start and the training scripts run it from.
set_target_properties(vmp PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/vmp)

# The quick start's accuracy clip: CMU 35_03, a walk (a validation take: no stage trained on it), drawn
# on the synthetic body (needs a Vulkan device at build time, lavapipe will do).
set(data ${PROJECT_SOURCE_DIR}/vmp/data)
set(VMP_DEMO_CLIP ${PROJECT_BINARY_DIR}/share/vmp/walk.mp4)
set(VMP_DEMO_LABELS ${PROJECT_BINARY_DIR}/share/vmp/walk_labels.json)  # its true joints, for `vmp eval --capture`
add_custom_command(OUTPUT ${VMP_DEMO_CLIP} ${VMP_DEMO_LABELS}
                   COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/share/vmp
                   COMMAND vmp render ${data}/walk_35_03.npz -o ${VMP_DEMO_CLIP} --labels ${VMP_DEMO_LABELS} --quiet
                   DEPENDS vmp ${data}/walk_35_03.npz
                   COMMENT "Rendering the bundled walk clip (share/vmp/walk.mp4)" VERBATIM)
add_custom_target(vmp_demo_clip ALL DEPENDS ${VMP_DEMO_CLIP})
