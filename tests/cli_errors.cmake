# SPDX-License-Identifier: MIT
# What a user sees when Vulkan is missing or the device choice is wrong: a clear message and a
# non-zero exit, never a crash. Usage: cmake -DBENCH=path/to/vmp_bench -P cli_errors.cmake
cmake_minimum_required(VERSION 3.20)
function(expect_failure what pattern)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc EQUAL 0)
    message(FATAL_ERROR "${what}: exited 0\n${out}\n${err}")
  endif()
  if(NOT rc MATCHES "^[0-9]+$")
    message(FATAL_ERROR "${what}: did not exit normally (${rc})\n${err}")
  endif()
  if(NOT "${out}${err}" MATCHES "${pattern}")
    message(FATAL_ERROR "${what}: message does not say '${pattern}':\n${out}\n${err}")
  endif()
endfunction()

expect_failure("no Vulkan driver" "no Vulkan driver found"
               ${CMAKE_COMMAND} -E env VK_ICD_FILENAMES=/nonexistent/vmp.json VK_DRIVER_FILES=/nonexistent/vmp.json
               "${BENCH}" --list-devices)
expect_failure("bad device index" "device index 99 is out of range" "${BENCH}" --device 99 ceiling)
expect_failure("bad device name" "no device name contains" "${BENCH}" --device no-such-gpu ceiling)
expect_failure("bad option" "mode: tiny not in" "${BENCH}" tiny)
message(STATUS "vmp_bench: clear errors and non-zero exits for a missing driver and bad device choices")
