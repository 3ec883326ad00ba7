# SPDX-License-Identifier: MIT
# The PyTorch port of BlazePose's landmark models (vmp/reference/tflite_graph.py, the --torch peer
# vmp_bench times BlazePose against) computes what the original runtime does: lite and full against
# the goldens of tests/data/blazepose (tests/blazepose/torch_port_check.py). Skips without a python3
# that imports torch (tests/skip.cmake).
#   cmake -DSOURCE=<source dir> -P blazepose_torch_port.cmake
cmake_minimum_required(VERSION 3.20)
include(${CMAKE_CURRENT_LIST_DIR}/torch_python.cmake)
vmp_require_torch()
execute_process(COMMAND ${torch_python} ${SOURCE}/tests/blazepose/torch_port_check.py lite full RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the PyTorch port of BlazePose disagrees with the original runtime's goldens")
endif()
