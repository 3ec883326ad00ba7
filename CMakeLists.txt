# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.20)
project(vmp VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VMP_WERROR "Treat compiler warnings as errors" OFF)
option(VMP_BUILD_TESTS "Build the GoogleTest suites" ON)
option(VMP_BUILD_BENCH "Build vmp_bench" ON)
option(VMP_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(VMP_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)

if(VMP_SANITIZE)
  # Every target, tests included; lavapipe itself is not instrumented, and leak checking is off
  # (.ci/sanitize says why).
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

find_package(Vulkan REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio objdetect)
# glslc (shaderc, built on glslang) compiles shaders/ to SPIR-V at build time; nothing compiles GLSL at run time.
find_program(GLSLC_EXECUTABLE glslc REQUIRED)

add_library(vmp_warnings INTERFACE)
target_compile_options(vmp_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                       -Wold-style-cast -Wcast-align -Wformat=2
                       # `VkXxxCreateInfo ci{VK_STRUCTURE_TYPE_...}` zero-fills the rest on purpose.
                       -Wno-missing-field-initializers)
if(VMP_WERROR)
  target_compile_options(vmp_warnings INTERFACE -Werror)
endif()

if(VMP_FUZZ)
  # The fuzzers' build: libFuzzer's coverage and ASan+UBSan on every library the fuzzers link (only
  # the fuzz_* targets are built here; tests/fuzz/run_fuzzers.sh).
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "VMP_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -g)
  add_link_options(-fsanitize=address,undefined)
endif()

include(cmake/shaders.cmake)

add_subdirectory(engine)
add_subdirectory(kernels)
add_subdirectory(vmp)
if(VMP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(VMP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# cmake --install: the libraries, their headers, the tools, the bundled data and a CMake package
# (find_package(vmp CONFIG) gives vmp::vmp and every library under it).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
# Each library exports as vmp::<name without the vmp_ prefix>; vmp::vmp is the embedding API
# (#include <vmp/vmp.h>), and linking it brings everything it needs.
set(VMP_LIBRARIES vmp_base vmp_engine vmp_shaders vmp_kernels vmp_math vmp_io vmp_body vmp_motion vmp_model_config
                  vmp_model vmp_tflite vmp_landmarks vmp_capture vmp_api)
foreach(lib IN LISTS VMP_LIBRARIES)
  string(REGEX REPLACE "^vmp_" "" export_name ${lib})
  set_target_properties(${lib} PROPERTIES EXPORT_NAME ${export_name})
endforeach()
set_target_properties(vmp_api PROPERTIES EXPORT_NAME vmp)
install(TARGETS ${VMP_LIBRARIES} EXPORT vmpTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vmp)
install(TARGETS vmp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(VMP_BUILD_BENCH)
  install(TARGETS vmp_bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(FILES bench/torch_peer.py tests/torch_goldens.py DESTINATION ${CMAKE_INSTALL_DATADIR}/vmp/bench)
endif()
install(DIRECTORY engine kernels vmp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vmp
        FILES_MATCHING PATTERN "*.h"
        PATTERN "reference" EXCLUDE PATTERN "cli" EXCLUDE PATTERN "examples" EXCLUDE PATTERN "data" EXCLUDE)
install(FILES ${PROJECT_BINARY_DIR}/vmp/generated/vmp/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vmp/vmp)
install(FILES ${PROJECT_BINARY_DIR}/shaders/generated/vmp_shaders.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vmp)
install(FILES ${PROJECT_BINARY_DIR}/kernels/generated/kernels/shader_tiles.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vmp/kernels)
install(FILES vmp/data/walk_131_01.npz vmp/data/walk_35_03.npz vmp/data/README.md ${PROJECT_BINARY_DIR}/share/vmp/walk.mp4
              ${PROJECT_BINARY_DIR}/share/vmp/walk_labels.json DESTINATION ${CMAKE_INSTALL_DATADIR}/vmp)
install(DIRECTORY vmp/data/prior vmp/data/capture vmp/data/capture_hrnet vmp/data/landmarks vmp/data/video DESTINATION ${CMAKE_INSTALL_DATADIR}/vmp)
# The PyTorch reference (training scripts, metrics, the model of record) and vmp_bench's --torch peer.
install(DIRECTORY vmp/reference/ DESTINATION ${CMAKE_INSTALL_DATADIR}/vmp/reference FILES_MATCHING PATTERN "*.py"
        PATTERN "__pycache__" EXCLUDE)
install(EXPORT vmpTargets NAMESPACE vmp:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vmp)
configure_package_config_file(cmake/vmpConfig.cmake.in ${PROJECT_BINARY_DIR}/vmpConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vmp)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/vmpConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/vmpConfig.cmake ${PROJECT_BINARY_DIR}/vmpConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vmp)
