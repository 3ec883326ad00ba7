# SPDX-License-Identifier: MIT
# The revision a run measured, read at every build (bench/revision.cmake).
set(VMP_REVISION_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/vmp_revision.h)
add_custom_target(vmp_revision
                  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${VMP_REVISION_HEADER}
                          -P ${CMAKE_CURRENT_SOURCE_DIR}/revision.cmake
                  BYPRODUCTS ${VMP_REVISION_HEADER} COMMENT "vmp_bench: the source revision" VERBATIM)

add_executable(vmp_bench main.cpp ceiling.cpp timing.cpp report.cpp json_report.cpp torch_peer.cpp
               bench_elementwise.cpp bench_gemm.cpp bench_transformer.cpp bench_conv.cpp bench_mobile.cpp bench_hrnet.cpp bench_smpl.cpp bench_motion.cpp
               bench_video.cpp bench_pipeline.cpp bench_blazepose.cpp bench_live.cpp model_weights.cpp shipped_capture.cpp stage_goldens.cpp vector_widths.cpp)
target_link_libraries(vmp_bench PRIVATE vmp_kernels vmp_capture vmp_io vmp_landmarks CLI11::CLI11 nlohmann_json::nlohmann_json vmp_warnings)
add_dependencies(vmp_bench vmp_revision)
target_include_directories(vmp_bench PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(vmp_bench PRIVATE VMP_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
                           VMP_TORCH_PEER_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/torch_peer.py"
                           VMP_TORCH_GOLDENS_SCRIPT="${PROJECT_SOURCE_DIR}/tests/torch_goldens.py"
                           VMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" VMP_BINARY_DIR="${PROJECT_BINARY_DIR}")
