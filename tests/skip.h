// SPDX-License-Identifier: MIT
// The one way a test skips. A skip names why (a tag) and is visible to ctest as a skip, not a pass
// (ctest's SKIP_REGULAR_EXPRESSION matches GoogleTest's "[  SKIPPED ]"). With VMP_REQUIRE_ALL=1 (CI
// sets it in .ci/test) a skip is a failure that prints its reason, unless its tag is declared in
// VMP_ALLOW_SKIP (comma-separated, e.g. "shared-data"), so CI cannot go green on a test that did
// not run. Tags:
//   torch        no python3 that imports torch (the PyTorch reference's goldens)
//   shared-data  ../shared/data (the motion capture beside the checkout) is not there
//   device       the device lacks a capability the test needs (a GPU without timestamps, say)
//   user         the user's own setting turned the checked feature off (VMP_VALIDATE=0)
//   slurm        Slurm and munge are not installed (tests/slurm/batch_on_slurm.sh, a bash test)
//   browser      node, tests/browser's npm packages or chromium are missing (tests/browser/run.sh), or
//                vmp/landmarks/upstream's (BlazePose's .tflite files and the original TFLite runtime)
//   blender      Blender is not installed (tests/blender/gltf_in_blender.sh)
//   ffmpeg       the ffmpeg command is not installed (test_capture_live's pipe)
#pragma once
#include <gtest/gtest.h>

#include <string>

namespace vmp_test {

// True when a skip tagged `tag` may happen: VMP_REQUIRE_ALL is unset or "0", or the tag is listed in
// VMP_ALLOW_SKIP.
bool skip_allowed(const std::string& tag);

// ../shared/data/<sub> beside the checkout (VMP_SHARED_DATA overrides the folder), or "" if absent.
std::string shared_data(const std::string& sub);

}  // namespace vmp_test

// In a test body or SetUp: skips with `reason` (anything that streams), or fails under
// VMP_REQUIRE_ALL=1 when `tag` is not declared in VMP_ALLOW_SKIP.
#define VMP_SKIP(tag, reason)                                                                           \
  do {                                                                                                  \
    if (!::vmp_test::skip_allowed(tag)) {                                                               \
      GTEST_FAIL() << "would skip [" << (tag) << "] but VMP_REQUIRE_ALL=1 and VMP_ALLOW_SKIP does not " \
                   << "declare it: " << reason;                                                         \
    }                                                                                                   \
    GTEST_SKIP() << "[" << (tag) << "] " << reason;                                                     \
  } while (0)
