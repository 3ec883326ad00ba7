#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Builds the libFuzzer targets with clang (build-fuzz/) and runs each for SECONDS (default 20) from
# the committed seed corpus (tests/fuzz/corpus/<target>; new inputs go to a scratch copy), printing
# the executions per target. A crash stops with its input under build-fuzz/crashes/: fix the parser,
# then add the input to tests/fuzz/regressions/<target>/ and its line to expected.txt there
# (test_fuzz_regressions replays every target's inputs through the same entry point and says how).
# The mutation seed is fixed (VMP_FUZZ_SEED, default 1) and the scratch corpus starts empty, so a
# short CI run replays the start of a longer local run with the same seed: run long here first.
#   bash tests/fuzz/run_fuzzers.sh [SECONDS]   (VMP_FUZZ_SEED=N for another sequence)
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds="${1:-20}"
seed="${VMP_FUZZ_SEED:-1}"
targets=(safetensors npz bvh boxes config asf_amc rig_map tflite)
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ -DVMP_FUZZ=ON \
  -DVMP_BUILD_BENCH=OFF > build-fuzz.log
cmake --build build-fuzz --target "${targets[@]/#/fuzz_}" >> build-fuzz.log
mkdir -p build-fuzz/crashes
status=0
for t in "${targets[@]}"; do
  scratch="build-fuzz/corpus/$t"
  rm -rf "$scratch" && mkdir -p "$scratch"
  log="build-fuzz/fuzz_$t.log"
  if build-fuzz/tests/fuzz_"$t" -max_total_time="$seconds" -seed="$seed" -timeout=10 -rss_limit_mb=2048 \
       -artifact_prefix="build-fuzz/crashes/$t-" "$scratch" "tests/fuzz/corpus/$t" > "$log" 2>&1; then
    echo "fuzz_$t: $(grep -o 'Done [0-9]* runs in [0-9]* second(s)' "$log"), no finding"
  else
    echo "fuzz_$t: FOUND A CRASH (see $log and build-fuzz/crashes/)"
    grep -E "ERROR|SUMMARY" "$log" | head -3
    status=1
  fi
done
exit $status
