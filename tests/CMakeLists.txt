# SPDX-License-Identifier: MIT
find_package(GTest REQUIRED)

add_library(vmp_test_support STATIC kernel_check.cpp torch_golden.cpp skip.cpp body_reference.cpp)
target_link_libraries(vmp_test_support PUBLIC vmp_kernels vmp_capture vmp_view vmp_api GTest::gtest PRIVATE vmp_warnings)
target_compile_definitions(vmp_test_support PRIVATE VMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# One executable per area; each is one ctest entry so a binary opens the device once.
function(vmp_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE vmp_test_support GTest::gtest_main vmp_warnings)
  add_test(NAME ${name} COMMAND ${name})
  # Validation (with synchronization checks) is on for every test; a message fails the test.
  # A GTEST_SKIP (tests/skip.h) shows as a skip in ctest's summary, not as a pass.
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "VMP_VALIDATE=sync;VMP_LOG=warn" TIMEOUT 600
                       SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endfunction()

# On AVX-512 hosts vmp runs lavapipe at 512 bits, 16-lane subgroups (engine/driver_knobs.h); this runs
# a kernel test again at Mesa's default 256 bits, 8-lane subgroups, so both kernel variants stay tested.
function(vmp_test_at_256_bits name)
  add_test(NAME ${name}_256bit COMMAND ${name})
  set_tests_properties(${name}_256bit PROPERTIES ENVIRONMENT "VMP_VALIDATE=sync;VMP_LOG=warn;LP_NATIVE_VECTOR_WIDTH=256"
                       TIMEOUT 600 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endfunction()

vmp_test(test_device test_device.cpp)
vmp_test(test_buffer test_buffer.cpp)
vmp_test(test_elementwise test_elementwise.cpp)
vmp_test(test_gemm test_gemm.cpp)
vmp_test(test_attention test_attention.cpp)
vmp_test(test_layernorm test_layernorm.cpp)
vmp_test(test_sequence_ops test_sequence_ops.cpp)
foreach(kernel_test test_device test_gemm test_attention test_layernorm test_sequence_ops)
  vmp_test_at_256_bits(${kernel_test})
endforeach()

if(VMP_BUILD_BENCH)
  add_test(NAME vmp_bench_smoke
           COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:vmp_bench> -DOUT=${CMAKE_CURRENT_BINARY_DIR}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/bench_smoke.cmake)
  set_tests_properties(vmp_bench_smoke PROPERTIES ENVIRONMENT "VMP_VALIDATE=sync;VMP_LOG=warn" TIMEOUT 600)
  add_test(NAME vmp_bench_torch_peer
           COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:vmp_bench> -DOUT=${CMAKE_CURRENT_BINARY_DIR}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/bench_torch_peer.cmake)
  set_tests_properties(vmp_bench_torch_peer PROPERTIES ENVIRONMENT "VMP_LOG=warn" TIMEOUT 900
                       SKIP_REGULAR_EXPRESSION "SKIPPED:")
endif()

vmp_test(test_planner test_planner.cpp)
vmp_test(test_safetensors test_safetensors.cpp)
vmp_test(test_executor test_executor.cpp)
vmp_test(test_ops test_ops.cpp)
vmp_test(test_transformer_graph test_transformer_graph.cpp)
vmp_test(test_model_api test_model_api.cpp)

if(VMP_FUZZ)
  # libFuzzer targets for every parser of outside input, each linking the Vulkan-free library that
  # holds its parser (the top-level CMakeLists.txt instruments everything for coverage).
  function(vmp_fuzzer name)
    add_executable(${name} fuzz/${name}.cpp)
    target_link_libraries(${name} PRIVATE ${ARGN})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  endfunction()
  vmp_fuzzer(fuzz_safetensors vmp_base)
  vmp_fuzzer(fuzz_npz vmp_io vmp_body)
  vmp_fuzzer(fuzz_bvh vmp_io)
  vmp_fuzzer(fuzz_boxes vmp_io)
  vmp_fuzzer(fuzz_config vmp_model_config)
  vmp_fuzzer(fuzz_asf_amc vmp_motion)
  vmp_fuzzer(fuzz_rig_map vmp_motion)
  vmp_fuzzer(fuzz_tflite vmp_tflite)
  target_include_directories(fuzz_tflite PRIVATE ${PROJECT_SOURCE_DIR})
endif()
vmp_test(test_conv2d test_conv2d.cpp)
vmp_test(test_winograd test_winograd.cpp)
vmp_test(test_resize test_resize.cpp)
vmp_test(test_depthwise test_depthwise.cpp)
vmp_test(test_pool test_pool.cpp)
vmp_test(test_crop test_crop.cpp)
vmp_test(test_keypoints test_keypoints.cpp)
vmp_test(test_image_ops test_image_ops.cpp)
vmp_test(test_hrnet test_hrnet.cpp)
vmp_test(test_rotation_smpl test_rotation_smpl.cpp)
vmp_test(test_smpl_model test_smpl_model.cpp)
foreach(kernel_test test_ops test_transformer_graph test_conv2d test_winograd test_resize test_keypoints test_image_ops test_hrnet test_rotation_smpl)
  vmp_test_at_256_bits(${kernel_test})
endforeach()

if(VMP_BUILD_BENCH)
  add_test(NAME vmp_bench_errors
           COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:vmp_bench> -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_errors.cmake)
  set_tests_properties(vmp_bench_errors PROPERTIES ENVIRONMENT "VMP_LOG=warn" TIMEOUT 120)
endif()
vmp_test(test_synthetic_body test_synthetic_body.cpp)
vmp_test(test_synthetic_views test_synthetic_views.cpp)
target_compile_definitions(test_synthetic_views PRIVATE VMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vmp_test(test_cmu_retarget test_cmu_retarget.cpp)
vmp_test(test_rigs test_rigs.cpp)
vmp_test(test_dataset test_dataset.cpp)
vmp_test(test_motion_kind test_motion_kind.cpp)
vmp_test(test_prior_heldout test_prior_heldout.cpp)
vmp_test(test_rectify_guard test_rectify_guard.cpp)
target_compile_definitions(test_rectify_guard PRIVATE VMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_definitions(test_prior_heldout PRIVATE VMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vmp_test(test_line_plot test_line_plot.cpp)
target_link_libraries(test_line_plot PRIVATE vmp_plot vmp_capture ${OpenCV_LIBS})
target_compile_definitions(test_line_plot PRIVATE VMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_definitions(test_dataset PRIVATE VMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_definitions(test_cmu_retarget PRIVATE VMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The SMPL pickle converter on a stand-in pickle with the official file's structure, then the C++
# loader on its output (needs a python3 with numpy; CI installs it).
add_executable(vmp_load_body load_body_main.cpp)
target_link_libraries(vmp_load_body PRIVATE vmp_body vmp_warnings)
add_test(NAME convert_smpl_pickle
         COMMAND sh -c "/usr/bin/python3 ${PROJECT_SOURCE_DIR}/vmp/reference/convert_smpl.py --self-test ${CMAKE_CURRENT_BINARY_DIR} && $<TARGET_FILE:vmp_load_body> ${CMAKE_CURRENT_BINARY_DIR}/fake_smpl.safetensors && $<TARGET_FILE:vmp_load_body> ${CMAKE_CURRENT_BINARY_DIR}/fake_smpl.npz")
# The docs' generated figures: the filler, and every figure drawn from the shipped weights or the recorded
# benchmark run equal to what those files say (docs/DEVELOPMENT.md, "Pictures and headline figures").
add_test(NAME docs_figures
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs_figures_test.py ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/docs_figures)
vmp_test(test_motion_model test_motion_model.cpp)
target_compile_definitions(test_motion_model PRIVATE VMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vmp_test(test_capture_mirror test_capture_mirror.cpp)
vmp_test(test_image_point_fit test_image_point_fit.cpp)
vmp_test(test_motion_fit test_motion_fit.cpp)
target_compile_definitions(test_motion_fit PRIVATE VMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vmp_test(test_motion_files test_motion_files.cpp)
vmp_test(test_parser_errors test_parser_errors.cpp)
# The fuzz targets' own entry points, built without libFuzzer, replay the inputs kept in
# tests/fuzz/regressions/ in every build (and under the sanitizers in .ci/sanitize).
vmp_test(test_fuzz_regressions test_fuzz_regressions.cpp fuzz/fuzz_safetensors.cpp fuzz/fuzz_npz.cpp fuzz/fuzz_bvh.cpp
         fuzz/fuzz_boxes.cpp fuzz/fuzz_config.cpp fuzz/fuzz_asf_amc.cpp fuzz/fuzz_rig_map.cpp fuzz/fuzz_tflite.cpp)
target_compile_definitions(test_fuzz_regressions PRIVATE VMP_FUZZ_REPLAY VMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(test_fuzz_regressions PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(test_fuzz_regressions PRIVATE vmp_tflite)
target_link_libraries(test_motion_files PRIVATE ${OpenCV_LIBS})
target_compile_definitions(test_motion_files PRIVATE VMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vmp_test(test_vmp_tool test_vmp_tool.cpp)
target_link_libraries(test_vmp_tool PRIVATE ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
target_compile_definitions(test_vmp_tool PRIVATE VMP_TOOL="$<TARGET_FILE:vmp>" VMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_vmp_tool vmp)
add_test(NAME install_consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSOURCE=${PROJECT_SOURCE_DIR}
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/install_consumer -DGENERATOR=${CMAKE_GENERATOR}
                 -DWITH_BENCH=${VMP_BUILD_BENCH}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.cmake)
set_tests_properties(install_consumer PROPERTIES ENVIRONMENT "VMP_VALIDATE=sync;VMP_LOG=warn" TIMEOUT 600)
vmp_test(test_session test_session.cpp)
target_link_libraries(test_session PRIVATE vmp_capture ${OpenCV_LIBS})
target_compile_definitions(test_session PRIVATE VMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vmp_test(test_metrics test_metrics.cpp)
add_test(NAME training_smoke
         COMMAND ${CMAKE_COMMAND} -DVMP=$<TARGET_FILE:vmp> -DSOURCE=${PROJECT_SOURCE_DIR}
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/training_smoke -P ${CMAKE_CURRENT_SOURCE_DIR}/training_smoke.cmake)
set_tests_properties(training_smoke PROPERTIES ENVIRONMENT "VMP_VALIDATE=sync;VMP_LOG=warn" TIMEOUT 600
                     SKIP_REGULAR_EXPRESSION "SKIPPED:")
add_test(NAME synth_jobs
         COMMAND ${CMAKE_COMMAND} -DVMP=$<TARGET_FILE:vmp> -DSOURCE=${PROJECT_SOURCE_DIR}
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/synth_jobs -P ${CMAKE_CURRENT_SOURCE_DIR}/synth_jobs.cmake)
set_tests_properties(synth_jobs PROPERTIES ENVIRONMENT "VMP_VALIDATE=sync;VMP_LOG=warn" TIMEOUT 300)
vmp_test(test_reliability test_reliability.cpp)
vmp_test(test_batch test_batch.cpp)
vmp_test(test_gltf test_gltf.cpp)
vmp_test(test_view_page test_view_page.cpp)
target_compile_definitions(test_view_page PRIVATE VMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_definitions(test_gltf PRIVATE VMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Batch capture on a real single-node Slurm cluster the test starts itself (slurm-wlm, munge).
add_test(NAME batch_on_slurm
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/batch_on_slurm.sh $<TARGET_FILE:vmp> ${CMAKE_CURRENT_BINARY_DIR}/batch_on_slurm)
set_tests_properties(batch_on_slurm PROPERTIES ENVIRONMENT "VMP_LOG=warn" TIMEOUT 600 SKIP_REGULAR_EXPRESSION "SKIPPED:")

# Node.js tests (tests/browser/run.sh: they skip without node, their npm packages or chromium, and
# fail so under VMP_REQUIRE_ALL): every .glb vmp writes through the Khronos glTF validator, and the
# viewer pages of vmp view / capture --html in headless Chromium, screenshots checked.
foreach(script validate_gltf view_in_chromium)
  add_test(NAME ${script}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser/run.sh ${script}.mjs --vmp $<TARGET_FILE:vmp>
                   --out ${CMAKE_CURRENT_BINARY_DIR}/${script})
  set_tests_properties(${script} PROPERTIES ENVIRONMENT "VMP_LOG=warn" TIMEOUT 600 SKIP_REGULAR_EXPRESSION "SKIPPED:")
endforeach()
# The same files imported by Blender, headless (tests/blender; skips without Debian's blender).
add_test(NAME gltf_in_blender
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/blender/gltf_in_blender.sh $<TARGET_FILE:vmp> ${CMAKE_CURRENT_BINARY_DIR}/gltf_in_blender)
set_tests_properties(gltf_in_blender PROPERTIES ENVIRONMENT "VMP_LOG=warn" TIMEOUT 600 SKIP_REGULAR_EXPRESSION "SKIPPED:")

# BlazePose on the engine against the original TFLite runtime (goldens committed; regenerated with
# Node when vmp/landmarks/upstream's packages are installed).
vmp_test(test_blazepose test_blazepose.cpp)
target_link_libraries(test_blazepose PRIVATE vmp_landmarks ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
target_compile_definitions(test_blazepose PRIVATE VMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME blazepose_torch_port COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/blazepose_torch_port.cmake)
set_tests_properties(blazepose_torch_port PROPERTIES TIMEOUT 300 SKIP_REGULAR_EXPRESSION "SKIPPED:")
vmp_test(test_tflite test_tflite.cpp)
target_link_libraries(test_tflite PRIVATE vmp_tflite)
target_include_directories(test_tflite PRIVATE ${PROJECT_SOURCE_DIR})
vmp_test(test_capture_stream test_capture_stream.cpp)
target_link_libraries(test_capture_stream PRIVATE vmp_capture ${OpenCV_LIBS})
target_compile_definitions(test_capture_stream PRIVATE VMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vmp_test(test_capture_live test_capture_live.cpp)
target_link_libraries(test_capture_live PRIVATE vmp_capture ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
target_compile_definitions(test_capture_live PRIVATE VMP_TOOL="$<TARGET_FILE:vmp>" VMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_capture_live vmp)
