# SPDX-License-Identifier: MIT
# The CMake-script tests' way to skip, with the rule of tests/skip.h: with VMP_REQUIRE_ALL=1 a skip
# fails instead, unless VMP_ALLOW_SKIP (comma-separated) declares its tag.
#   include(${CMAKE_CURRENT_LIST_DIR}/skip.cmake)
#   vmp_skip(torch "no python3 that imports torch")        the whole test: prints "SKIPPED: [tag] reason"
#                                                          (the entry's SKIP_REGULAR_EXPRESSION makes
#                                                          ctest report a skip) and returns
#   vmp_skip_check(torch "the installed peer")             one check of a test that goes on without it:
#                                                          prints "NOTE: not checked [tag]: reason"

# Fails when a skip tagged `tag` is not allowed; `what` says what would be skipped.
function(vmp_fail_unless_skip_allowed tag what reason)
  # list(FIND), not IN_LIST: `cmake -P` scripts run with the old policies, where IN_LIST is no operator.
  string(REPLACE "," ";" allowed "$ENV{VMP_ALLOW_SKIP}")
  list(FIND allowed "${tag}" declared)
  if(NOT "$ENV{VMP_REQUIRE_ALL}" STREQUAL "" AND NOT "$ENV{VMP_REQUIRE_ALL}" STREQUAL "0" AND declared EQUAL -1)
    message(FATAL_ERROR "would skip ${what}[${tag}] but VMP_REQUIRE_ALL=1 and VMP_ALLOW_SKIP does not declare it: ${reason}")
  endif()
endfunction()

macro(vmp_skip tag reason)
  vmp_fail_unless_skip_allowed("${tag}" "" "${reason}")
  message("SKIPPED: [${tag}] ${reason}")
  return()
endmacro()

function(vmp_skip_check tag reason)
  vmp_fail_unless_skip_allowed("${tag}" "a check " "${reason}")
  message("NOTE: not checked [${tag}]: ${reason}")
endfunction()
