# SPDX-License-Identifier: MIT
# The CMake-script tests' way to skip, with the rule of tests/skip.h: prints "SKIPPED: [tag] reason"
# (the entry's SKIP_REGULAR_EXPRESSION makes ctest report a skip) and returns from the script; with
# VMP_REQUIRE_ALL=1 it fails instead, unless VMP_ALLOW_SKIP (comma-separated) declares the tag.
#   include(${CMAKE_CURRENT_LIST_DIR}/skip.cmake)
#   vmp_skip(torch "no python3 that imports torch")
macro(vmp_skip tag reason)
  string(REPLACE "," ";" _vmp_allowed "$ENV{VMP_ALLOW_SKIP}")
  if(NOT "$ENV{VMP_REQUIRE_ALL}" STREQUAL "" AND NOT "$ENV{VMP_REQUIRE_ALL}" STREQUAL "0"
     AND NOT "${tag}" IN_LIST _vmp_allowed)
    message(FATAL_ERROR "would skip [${tag}] but VMP_REQUIRE_ALL=1 and VMP_ALLOW_SKIP does not declare it: ${reason}")
  endif()
  message("SKIPPED: [${tag}] ${reason}")
  return()
endmacro()

# For one check inside a test that goes on without it: the same failure under VMP_REQUIRE_ALL=1,
# else a printed note that the check did not run.
function(vmp_skip_check tag reason)
  string(REPLACE "," ";" allowed "$ENV{VMP_ALLOW_SKIP}")
  if(NOT "$ENV{VMP_REQUIRE_ALL}" STREQUAL "" AND NOT "$ENV{VMP_REQUIRE_ALL}" STREQUAL "0" AND NOT "${tag}" IN_LIST allowed)
    message(FATAL_ERROR "would skip a check [${tag}] but VMP_REQUIRE_ALL=1 and VMP_ALLOW_SKIP does not declare it: ${reason}")
  endif()
  message("NOTE: not checked [${tag}]: ${reason}")
endfunction()
