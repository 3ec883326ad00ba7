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

include(cmake/shaders.cmake)

add_subdirectory(engine)
add_subdirectory(shaders)
add_subdirectory(kernels)
add_subdirectory(vmp)
if(VMP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(VMP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
