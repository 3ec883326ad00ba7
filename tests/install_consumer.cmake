# SPDX-License-Identifier: MIT
# Installs the build to a temporary prefix, then builds and runs vmp/examples/consumer against it as
# an outside project would: nothing from the build or source folder on its include path.
#   cmake -DBUILD=<build dir> -DSOURCE=<source dir> -DOUT=<scratch dir> -DGENERATOR=<generator> -P install_consumer.cmake
file(REMOVE_RECURSE ${OUT}/prefix ${OUT}/consumer)
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD} --prefix ${OUT}/prefix RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed (${rc})")
endif()
set(expected bin/vmp)
if(WITH_BENCH)
  list(APPEND expected bin/vmp_bench share/vmp/bench/torch_peer.py share/vmp/bench/torch_goldens.py)
endif()
foreach(f ${expected} include/vmp/vmp/vmp.h include/vmp/vmp/version.h lib/cmake/vmp/vmpConfig.cmake
          share/vmp/walk_131_01.npz share/vmp/walk.mp4 share/vmp/walk_labels.json share/vmp/prior/motion_generator.safetensors
          share/vmp/reference/model.py share/vmp/reference/train_prior.py)
  if(NOT EXISTS ${OUT}/prefix/${f})
    message(FATAL_ERROR "the install lacks ${f}")
  endif()
endforeach()
# The installed --torch peer imports the installed reference (the source tree's lies elsewhere): its
# imports run before argparse answers --help.
include(${CMAKE_CURRENT_LIST_DIR}/torch_python.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/skip.cmake)
if(WITH_BENCH AND NOT torch_python)
  vmp_skip_check(torch "the installed vmp_bench --torch peer: no python3 that imports torch")
elseif(WITH_BENCH)
  execute_process(COMMAND ${torch_python} -B ${OUT}/prefix/share/vmp/bench/torch_peer.py --help
                  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "the installed torch_peer.py does not start (${rc}):\n${err}")
  endif()
  # The installed golden maker (vmp_bench verifies its stage entries with it) finds the installed
  # reference: one small case, run from the install.
  execute_process(COMMAND ${torch_python} -B ${OUT}/prefix/share/vmp/bench/torch_goldens.py hrnet_macs
                          ${OUT}/golden.safetensors 8 64
                  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
  if(NOT rc EQUAL 0 OR NOT EXISTS ${OUT}/golden.safetensors)
    message(FATAL_ERROR "the installed torch_goldens.py does not run (${rc}):\n${err}")
  endif()
endif()
execute_process(COMMAND ${OUT}/prefix/bin/vmp --version OUTPUT_VARIABLE version RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR NOT version MATCHES "^vmp [0-9]+\\.[0-9]+\\.[0-9]+")
  message(FATAL_ERROR "installed vmp --version gave '${version}' (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE}/vmp/examples/consumer -B ${OUT}/consumer -G ${GENERATOR}
                        -DCMAKE_PREFIX_PATH=${OUT}/prefix -DCMAKE_BUILD_TYPE=Release
                RESULT_VARIABLE rc OUTPUT_VARIABLE log ERROR_VARIABLE log)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring the consumer failed:\n${log}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${OUT}/consumer RESULT_VARIABLE rc OUTPUT_VARIABLE log ERROR_VARIABLE log)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building the consumer failed:\n${log}")
endif()
# Its compile lines name only the prefix (and system folders).
file(GLOB_RECURSE files ${OUT}/consumer/*.ninja ${OUT}/consumer/*flags.make)
foreach(f ${files})
  file(READ ${f} text)
  string(REPLACE "${OUT}/prefix" "<prefix>" text "${text}")  # the prefix may lie under the build folder
  foreach(forbidden ${BUILD} ${SOURCE}/engine ${SOURCE}/vmp/ ${SOURCE}/kernels)
    string(FIND "${text}" "-I${forbidden}" at)
    string(FIND "${text}" "-isystem ${forbidden}" at2)
    if(NOT at EQUAL -1 OR NOT at2 EQUAL -1)
      message(FATAL_ERROR "${f} puts ${forbidden} on the include path")
    endif()
  endforeach()
endforeach()
execute_process(COMMAND ${OUT}/consumer/vmp_consumer RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the consumer failed (${rc})")
endif()
foreach(expect "/share/vmp/prior): 75 frames at 25 fps -> 75 frames at 25 fps" "capture: 8 frames"
               "decode with 3 values: vmp::Error invalid_argument")
  string(FIND "${out}" "${expect}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "the consumer's output lacks '${expect}'")
  endif()
endforeach()
