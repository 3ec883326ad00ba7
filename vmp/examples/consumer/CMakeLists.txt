# SPDX-License-Identifier: MIT
# A program that uses an installed vmp: cmake -S . -B build -DCMAKE_PREFIX_PATH=/where/vmp/is/installed
cmake_minimum_required(VERSION 3.20)
project(vmp_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(vmp 0.1 CONFIG REQUIRED)
add_executable(vmp_consumer main.cpp)
target_link_libraries(vmp_consumer PRIVATE vmp::vmp)
target_compile_definitions(vmp_consumer PRIVATE VMP_DATA_DIR="${vmp_DATA_DIR}")
