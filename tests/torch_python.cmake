# SPDX-License-Identifier: MIT
# Sets torch_python to the first interpreter that imports torch (Debian's python3-torch lives on the
# system /usr/bin/python3, which need not be the first python3 on PATH), or to "" if none does.
#   include(${CMAKE_CURRENT_LIST_DIR}/torch_python.cmake)
#   vmp_require_torch()   a script test that needs it: skips (tests/skip.cmake) where there is none
set(torch_python "")
foreach(candidate /usr/bin/python3 python3)
  execute_process(COMMAND ${candidate} -c "import torch" RESULT_VARIABLE torch_rc OUTPUT_QUIET ERROR_QUIET)
  if(torch_rc EQUAL 0)
    set(torch_python ${candidate})
    break()
  endif()
endforeach()

include(${CMAKE_CURRENT_LIST_DIR}/skip.cmake)
# A macro, so that the skip's return() leaves the calling script.
macro(vmp_require_torch)
  if(NOT torch_python)
    vmp_skip(torch "no python3 that imports torch (Debian: apt-get install python3-torch)")
  endif()
endmacro()
