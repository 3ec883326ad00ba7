# SPDX-License-Identifier: MIT
# `vmp synth --jobs N` writes the same files, byte for byte, as one process: each job draws every view
# and renders only its own, so the split cannot change what a seed means. Also: a job's failure fails
# the command, and a missing motion is refused before any folder is made.
#   cmake -DVMP=<vmp> -DSOURCE=<source dir> -DOUT=<scratch> -P synth_jobs.cmake
file(REMOVE_RECURSE ${OUT})
set(walk ${SOURCE}/vmp/data/walk_131_01.npz)
set(views 5)
foreach(jobs 1 2 3)
  execute_process(COMMAND ${VMP} synth ${walk} -o ${OUT}/jobs${jobs} --views ${views} --frames 6 --size 96 --seed 4
                          --landmarks lite --jobs ${jobs} -q
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "vmp synth --jobs ${jobs} failed (${rc}):\n${out}\n${err}")
  endif()
  file(GLOB written ${OUT}/jobs${jobs}/*.npz)
  list(LENGTH written n)
  if(NOT n EQUAL views)
    message(FATAL_ERROR "vmp synth --jobs ${jobs} wrote ${n} views, expected ${views}:\n${out}\n${err}")
  endif()
endforeach()
math(EXPR last_view "${views} - 1")
foreach(jobs 2 3)
  foreach(v RANGE ${last_view})
    string(LENGTH "${v}" digits)
    math(EXPR zeros "5 - ${digits}")
    string(REPEAT "0" ${zeros} pad)
    set(name view_${pad}${v}.npz)
    execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT}/jobs1/${name} ${OUT}/jobs${jobs}/${name}
                    RESULT_VARIABLE differ)
    if(NOT differ EQUAL 0)
      message(FATAL_ERROR "vmp synth --jobs ${jobs}: ${name} differs from the one process's")
    endif()
  endforeach()
endforeach()
execute_process(COMMAND ${VMP} synth ${OUT}/no_such_motion.npz -o ${OUT}/refused --views 3 --jobs 2
                RESULT_VARIABLE rc ERROR_VARIABLE err)
string(FIND "${err}" "no_such_motion.npz: cannot open" said)
if(rc EQUAL 0 OR said EQUAL -1 OR EXISTS ${OUT}/refused)
  message(FATAL_ERROR "vmp synth --jobs 2 on a missing motion: expected a clear error and no folder, got ${rc}:\n${err}")
endif()
# A job that fails (here: each one's output folder is a file) fails the whole command.
file(WRITE ${OUT}/a_file "")
execute_process(COMMAND ${VMP} synth ${walk} -o ${OUT}/a_file --views 3 --jobs 2 RESULT_VARIABLE rc ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "vmp synth --jobs 2 into a file: expected a failure, got:\n${err}")
endif()
