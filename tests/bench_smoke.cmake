# SPDX-License-Identifier: MIT
# vmp_bench as CI runs it: the tiny config, one timed run, a JSON report that parses and holds every
# entry, each verified against its reference before it was timed ("verified" in the JSON: kernels
# against their CPU references, stages against PyTorch goldens); and the test-only --break hook must
# turn a kernel entry and a stage entry into FAILED and a non-zero exit.
# Usage: cmake -DBENCH=path/to/vmp_bench -DOUT=dir -P bench_smoke.cmake
cmake_minimum_required(VERSION 3.20)
set(expected
  "scaled_add n=1M" "copy (shader) n=1M"
  "linear M=64 N=256 K=256" "linear M=64 N=768 K=256" "linear M=64 N=1024 K=256"
  "linear M=64 N=256 K=1024" "linear M=64 N=1024 K=1024" "gemm B[N,K] 64x1024x1024"
  "attention B=2 H=4 L=64 dh=64" "generator attention B=8 H=4 L=32 dh=32" "TransformerEncoderLayer 2x64x256 ff1024"
  "TransformerEncoderLayer 2x64x256 ff1024 (graph)"
  "conv3x3 64->64 @14x14" "conv1x1 64->32 @14x14" "stem conv3x3 s2 3->64 @32x32"
  "HRNet-W8 64x64 batch 1" "HRNet-W8 64x64 batch 4"
  "smpl 6D->vertices batch 1" "smpl 6D->vertices batch 16"
  "motion encoder tiny T=16" "motion generator tiny T=16" "motion encoder tiny T=128" "motion generator tiny T=128"
  "video encoder tiny T=8" "video encoder tiny 4 clips T=8" "capture tiny T=8")

include(${CMAKE_CURRENT_LIST_DIR}/run_bench.cmake)
run_bench("${OUT}/bench.json" all --config tiny --repeat 1)
if(err MATCHES "validation:")
  message(FATAL_ERROR "the validation layer reported problems during vmp_bench:\n${err}")
endif()
string(JSON n LENGTH "${report}" entries)
string(JSON gflops GET "${report}" ceilings gflops)
if(gflops LESS_EQUAL 0)
  message(FATAL_ERROR "no arithmetic ceiling in the report")
endif()
set(found "")
math(EXPR last "${n} - 1")
foreach(i RANGE ${last})
  string(JSON name GET "${report}" entries ${i} name)
  string(JSON ok GET "${report}" entries ${i} ok)
  if(NOT ok)
    message(FATAL_ERROR "entry ${name} FAILED in the report")
  endif()
  string(JSON verified GET "${report}" entries ${i} verified)
  if(NOT verified)
    string(JSON why ERROR_VARIABLE no_why GET "${report}" entries ${i} unverified_why)
    message(FATAL_ERROR "entry ${name} was timed without being verified against its reference: ${why}")
  endif()
  string(JSON ratio GET "${report}" entries ${i} ratio)
  if(ratio LESS_EQUAL 0)
    message(FATAL_ERROR "entry ${name} has no ratio to its ceiling")
  endif()
  list(APPEND found "${name}")
endforeach()
foreach(e IN LISTS expected)
  if(NOT e IN_LIST found)
    message(FATAL_ERROR "entry '${e}' missing from the JSON report; it has: ${found}")
  endif()
endforeach()

# The test-only --break hook corrupts an entry's output before verification: it must be FAILED.
function(expect_failed mode entry pattern message_regex)
  execute_process(COMMAND "${BENCH}" ${mode} --config tiny --repeat 1 --filter "^${entry}$" --break "${pattern}"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc EQUAL 0 OR NOT out MATCHES "${message_regex}")
    message(FATAL_ERROR "a deliberately wrong '${entry}' was not reported FAILED (exit ${rc})\n${out}\n${err}")
  endif()
endfunction()
expect_failed(kernels "linear M=64 N=256 K=256" "linear" "FAILED")
# A stage entry, which is verified on a PyTorch golden rather than a CPU reference.
expect_failed(stages "motion generator tiny T=16" "motion generator" "FAILED: raw motion disagrees with the PyTorch reference")

# --vector-widths on lavapipe: the same entry timed again at the other width, in a child process.
run_bench("${OUT}/widths.json" kernels --config tiny --repeat 1 --filter "^linear M=64 N=256 K=256$" --vector-widths)
set(widths "${report}")
string(JSON ran GET "${widths}" vector_widths ran)
if(ran)
  string(JSON here GET "${widths}" vector_widths this_run_bits)
  string(JSON there GET "${widths}" vector_widths child_bits)
  string(JSON timed LENGTH "${widths}" vector_widths entries)
  if(here EQUAL there OR NOT timed EQUAL 1 OR NOT out MATCHES "linear M=64 N=256 K=256 +[0-9.]+ ms +[0-9.]+ ms")
    message(FATAL_ERROR "--vector-widths did not time the entry at both widths (${here}, ${there} bits):\n${out}")
  endif()
elseif(NOT out MATCHES "vector widths: not compared: ")
  message(FATAL_ERROR "--vector-widths neither ran nor said why:\n${out}")
endif()
message(STATUS "vmp_bench smoke: ${n} entries verified and reported; the broken kernel and stage entries were FAILED; "
               "--vector-widths: ${ran}")
