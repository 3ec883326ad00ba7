# SPDX-License-Identifier: MIT
# `vmp_bench --torch` as a user runs it, in the tiny config: the PyTorch peer times every entry it
# shares with vmp in each of its modes (bench/torch_peer.py, MODES) and reports the fastest, named.
# Checked in the JSON report: each such entry has a PyTorch time, one of the known modes, the eager
# NCHW time beside it, and the reported time is the fastest of its modes (never slower than eager);
# the video entries name the chunk size their backbone ran in. Skips without a python3 that imports
# torch (tests/skip.cmake).
#   cmake -DBENCH=<vmp_bench> -DOUT=<scratch dir> -P bench_torch_peer.cmake
cmake_minimum_required(VERSION 3.20)
include(${CMAKE_CURRENT_LIST_DIR}/torch_python.cmake)
vmp_require_torch()
file(MAKE_DIRECTORY "${OUT}")
include(${CMAKE_CURRENT_LIST_DIR}/run_bench.cmake)
run_bench("${OUT}/bench_torch.json" all --config tiny --repeat 1 --torch)
string(JSON ran GET "${report}" torch ran)
if(NOT ran)
  string(JSON why GET "${report}" torch why_not)
  message(FATAL_ERROR "the PyTorch peer did not run: ${why}")
endif()
# The entries bench/torch_peer.py times (all but vmp's own: elementwise, SMPL, the graph variant).
set(peer_entries
  "linear M=64 N=256 K=256" "linear M=64 N=1024 K=1024" "attention B=2 H=4 L=64 dh=64"
  "generator attention B=8 H=4 L=32 dh=32"
  "TransformerEncoderLayer 2x64x256 ff1024" "conv3x3 64->64 @14x14" "conv1x1 64->32 @14x14"
  "stem conv3x3 s2 3->64 @32x32" "HRNet-W8 64x64 batch 1" "HRNet-W8 64x64 batch 4"
  "motion encoder tiny T=16" "motion generator tiny T=128"
  "video encoder tiny T=8" "video encoder tiny 4 clips T=8" "capture tiny T=8"
  "blazepose lite" "blazepose full" "blazepose lite batch 4" "blazepose full batch 4")
set(modes eager inference_mode channels_last torchscript_frozen optimize_for_inference "batch_first fast path")
string(JSON n LENGTH "${report}" entries)
math(EXPR last "${n} - 1")
set(checked 0)
foreach(i RANGE ${last})
  string(JSON name GET "${report}" entries ${i} name)
  list(FIND peer_entries "${name}" wanted)
  if(wanted EQUAL -1)
    continue()
  endif()
  string(JSON torch_ms ERROR_VARIABLE missing GET "${report}" entries ${i} torch_ms)
  if(missing)
    message(FATAL_ERROR "${name}: no PyTorch time in the report")
  endif()
  string(JSON mode GET "${report}" entries ${i} torch_mode)
  string(JSON eager_ms GET "${report}" entries ${i} torch_eager_ms)
  string(REGEX REPLACE ", backbone in chunks of [0-9]+$" "" base_mode "${mode}")
  list(FIND modes "${base_mode}" known)
  if(known EQUAL -1)
    message(FATAL_ERROR "${name}: PyTorch's fastest mode '${mode}' is none of the peer's modes")
  endif()
  if(name MATCHES "^(video encoder|capture)" AND NOT mode STREQUAL "eager" AND NOT mode MATCHES "backbone in chunks of [0-9]+$")
    message(FATAL_ERROR "${name}: the mode '${mode}' does not say the backbone's chunk size")
  endif()
  if(torch_ms GREATER eager_ms OR NOT eager_ms GREATER 0)
    message(FATAL_ERROR "${name}: PyTorch at its fastest (${torch_ms} ms, ${mode}) is slower than eager (${eager_ms} ms)")
  endif()
  message(STATUS "${name}: PyTorch ${torch_ms} ms (${mode}), eager ${eager_ms} ms")
  math(EXPR checked "${checked} + 1")
endforeach()
list(LENGTH peer_entries expected)
if(NOT checked EQUAL expected)
  message(FATAL_ERROR "found ${checked} of the ${expected} entries the peer times in the report")
endif()
if(NOT out MATCHES "PyTorch at its fastest mode per entry")
  message(FATAL_ERROR "vmp_bench --torch printed no peer table:\n${out}")
endif()
