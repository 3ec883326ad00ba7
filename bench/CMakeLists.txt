# SPDX-License-Identifier: MIT
execute_process(COMMAND git rev-parse --short HEAD WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
                OUTPUT_VARIABLE VMP_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT VMP_GIT_REVISION)
  set(VMP_GIT_REVISION "unknown")
endif()

add_executable(vmp_bench main.cpp ceiling.cpp timing.cpp report.cpp bench_elementwise.cpp bench_gemm.cpp)
target_link_libraries(vmp_bench PRIVATE vmp_kernels CLI11::CLI11 vmp_warnings)
target_compile_definitions(vmp_bench PRIVATE VMP_BUILD_TYPE="${CMAKE_BUILD_TYPE}" VMP_GIT_REVISION="${VMP_GIT_REVISION}")
