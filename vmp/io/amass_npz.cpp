// SPDX-License-Identifier: MIT
#include "vmp/io/amass_npz.h"

#include <algorithm>
#include <cmath>

#include "engine/error.h"

namespace vmp {

void check_finite(const std::vector<float>& v, const std::string& what) {
  for (size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) VMP_FAIL(what + ": value " + std::to_string(i) + " is not finite");
}

namespace {

// The array by name, which must hold numbers (a string array of the right shape has none).
const NpyArray& numeric(const NpzFile& f, const char* name, const std::string& path) {
  const NpyArray& a = f.get(name);
  if (a.values.size() != a.elements())
    VMP_FAIL(path + ": '" + name + "' holds " + a.dtype + ", not numbers");
  return a;
}

}  // namespace

MotionClip motion_from_npz(const NpzFile& f, const std::string& path) {
  MotionClip m;
  const NpyArray& poses = numeric(f, "poses", path);
  if (poses.shape.size() != 2 || !(poses.shape[1] == 72 || poses.shape[1] == 156 || poses.shape[1] == 165))
    VMP_FAIL(path + ": 'poses' must be [frames, 72] (SMPL) or [frames, 156 / 165] (SMPL-H / SMPL-X)");
  if (poses.shape[0] > 100000000) VMP_FAIL(path + ": 'poses' has more frames than any motion (" + std::to_string(poses.shape[0]) + ")");
  m.frames = uint32_t(poses.shape[0]);
  if (m.frames == 0) VMP_FAIL(path + ": the motion has no frames");
  const size_t width = poses.shape[1];
  m.poses.assign(size_t(m.frames) * 72, 0.f);
  for (uint32_t t = 0; t < m.frames; ++t)
    for (size_t k = 0; k < (width == 72 ? 72 : 66); ++k) m.poses[size_t(t) * 72 + k] = float(poses.values[t * width + k]);
  if (f.has("trans")) {
    const NpyArray& tr = numeric(f, "trans", path);
    if (tr.shape != std::vector<uint64_t>{m.frames, 3}) VMP_FAIL(path + ": 'trans' must be [frames, 3] like 'poses'");
    m.trans.assign(tr.values.begin(), tr.values.end());
  } else {
    m.trans.assign(size_t(m.frames) * 3, 0.f);
  }
  m.betas.assign(10, 0.f);
  if (f.has("betas")) {
    const NpyArray& b = f.get("betas");
    const size_t n = std::min<size_t>(b.shape.empty() ? 0 : b.shape.back(), b.values.size());
    for (size_t k = 0; k < std::min<size_t>(10, n); ++k) m.betas[k] = float(b.values[k]);  // a row of [T, n] or [n]
  }
  m.fps = 25;
  for (const char* key : {"mocap_framerate", "mocap_frame_rate", "fps"})
    if (f.has(key) && !f.get(key).values.empty()) {
      m.fps = f.get(key).values[0];
      break;
    }
  if (!(m.fps > 0 && m.fps < 10000)) VMP_FAIL(path + ": the frame rate " + std::to_string(m.fps) + " is not usable");
  if (f.has("gender") && !f.get("gender").text.empty()) m.gender = f.get("gender").text[0];
  check_finite(m.poses, path + ": 'poses'");
  check_finite(m.trans, path + ": 'trans'");
  check_finite(m.betas, path + ": 'betas'");
  return m;
}

}  // namespace vmp
