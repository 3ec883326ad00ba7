// SPDX-License-Identifier: MIT
// An AMASS-style motion read from an .npz archive already parsed (vmp/io/npz.h): poses [T, 72] (SMPL)
// or [T, 156 / 165] (SMPL-H / SMPL-X: their first 22 joints are SMPL's, the hands set to rest),
// optional trans [T, 3], betas [n] or [T, n], mocap_framerate (or mocap_frame_rate, fps), gender.
// No Vulkan, no OpenCV: the npz fuzzer runs it on whatever parses.
#pragma once
#include <string>
#include <vector>

#include "vmp/io/motion_clip.h"
#include "vmp/io/npz.h"

namespace vmp {

// Throws engine::Error starting with `what`: missing or mis-shaped arrays, no frames, an unusable
// frame rate, NaN or Inf.
MotionClip motion_from_npz(const NpzFile& f, const std::string& what);

// Throws "<what>: value <i> is not finite" for the first NaN or Inf in `v` (every motion reader's
// last check).
void check_finite(const std::vector<float>& v, const std::string& what);

}  // namespace vmp
