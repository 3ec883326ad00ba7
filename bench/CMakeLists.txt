# SPDX-License-Identifier: MIT
execute_process(COMMAND git rev-parse --short HEAD WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
                OUTPUT_VARIABLE VMP_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT VMP_GIT_REVISION)
  set(VMP_GIT_REVISION "unknown")
endif()

add_executable(vmp_bench main.cpp ceiling.cpp timing.cpp report.cpp json_report.cpp torch_peer.cpp
               bench_elementwise.cpp bench_gemm.cpp bench_transformer.cpp bench_conv.cpp bench_mobile.cpp bench_hrnet.cpp bench_smpl.cpp bench_motion.cpp
               bench_video.cpp bench_pipeline.cpp bench_blazepose.cpp bench_live.cpp model_weights.cpp shipped_capture.cpp stage_goldens.cpp vector_widths.cpp)
target_link_libraries(vmp_bench PRIVATE vmp_kernels vmp_capture vmp_io vmp_landmarks CLI11::CLI11 nlohmann_json::nlohmann_json vmp_warnings)
target_compile_definitions(vmp_bench PRIVATE VMP_BUILD_TYPE="${CMAKE_BUILD_TYPE}" VMP_GIT_REVISION="${VMP_GIT_REVISION}"
                           VMP_TORCH_PEER_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/torch_peer.py"
                           VMP_TORCH_GOLDENS_SCRIPT="${PROJECT_SOURCE_DIR}/tests/torch_goldens.py"
                           VMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" VMP_BINARY_DIR="${PROJECT_BINARY_DIR}")
