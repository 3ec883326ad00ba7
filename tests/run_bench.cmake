# SPDX-License-Identifier: MIT
# run_bench(JSON args...): runs ${BENCH} with the args and --json JSON, fails the test on a non-zero
# exit (with its output), and sets out, err and report (the JSON text) in the caller's scope.
function(run_bench json)
  file(REMOVE "${json}")
  execute_process(COMMAND "${BENCH}" ${ARGN} --json "${json}" RESULT_VARIABLE rc OUTPUT_VARIABLE o ERROR_VARIABLE e)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "vmp_bench ${ARGN} exited with ${rc}\n${o}\n${e}")
  endif()
  file(READ "${json}" r)
  set(out "${o}" PARENT_SCOPE)
  set(err "${e}" PARENT_SCOPE)
  set(report "${r}" PARENT_SCOPE)
endfunction()
