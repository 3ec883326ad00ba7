// SPDX-License-Identifier: MIT
#include "vmp/motion/rectify_guard.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "engine/error.h"
#include "vmp/math/geometry.h"
#include "vmp/math/rotations.h"

namespace vmp {

namespace {

using Rot = std::array<float, 9>;

Rot rotation(const MotionClip& m, uint32_t t, int j) {
  Rot R;
  rot::axis_angle_to_matrix(&m.poses[size_t(t) * 72 + 3 * j], R.data());
  return R;
}

geo::Mat mat(const Rot& R) { return geo::from_rows(R.data()); }

// The axis-angle of A^T B: the turn from A to B in A's frame.
std::array<float, 3> turn_between(const Rot& A, const Rot& B) {
  Rot D;
  geo::to_rows(glm::transpose(mat(A)) * mat(B), D.data());
  std::array<float, 3> aa;
  rot::matrix_to_axis_angle(D.data(), aa.data());
  return aa;
}

double length(const std::array<float, 3>& a) { return std::sqrt(double(a[0]) * a[0] + double(a[1]) * a[1] + double(a[2]) * a[2]); }

// A * exp(s * turn): s of the way along the turn.
Rot along(const Rot& A, const std::array<float, 3>& turn, double s) {
  const std::array<float, 3> part{float(turn[0] * s), float(turn[1] * s), float(turn[2] * s)};
  Rot E, out;
  rot::axis_angle_to_matrix(part.data(), E.data());
  geo::to_rows(mat(A) * mat(E), out.data());
  return out;
}

void check_pair(const MotionClip& a, const MotionClip& b) {
  if (a.frames != b.frames || a.poses.size() != size_t(a.frames) * 72 || b.poses.size() != size_t(b.frames) * 72)
    VMP_FAIL("rectify guard: the input and the rectified motion differ in length (" + std::to_string(a.frames) + " and " +
             std::to_string(b.frames) + " frames)");
}

// Per joint, the mean squares of a frame's turn from the midpoint of its neighbours at lag 1 and lag 2.
// For white noise of mean square n2 both are 1.5 n2; the smooth motion's own part c2 (a second difference)
// grows 16-fold from lag 1 to lag 2. So c2 = (e2 - e1) / 15 and n2 = (e1 - c2) / 1.5.
struct JointSpectrum {
  double noise2 = 0, curve2 = 0;
};

std::vector<JointSpectrum> joint_spectra(const MotionClip& m) {
  std::vector<JointSpectrum> out(24);
  if (m.frames < 5) return out;
  for (int j = 0; j < 24; ++j) {
    double e[3] = {0, 0, 0};
    for (int lag = 1; lag <= 2; ++lag) {
      double sum = 0;
      for (uint32_t t = uint32_t(lag); t + lag < m.frames; ++t) {
        const Rot before = rotation(m, t - lag, j), after = rotation(m, t + lag, j);
        const double d = length(turn_between(along(before, turn_between(before, after), 0.5), rotation(m, t, j)));
        sum += d * d;
      }
      e[lag] = sum / (m.frames - 2 * lag);
    }
    const double c2 = std::max(0.0, (e[2] - e[1]) / 15);
    out[size_t(j)] = {std::max(0.0, (e[1] - c2) / 1.5), c2};
  }
  return out;
}

// Passes of the [1 2 1] / 4 kernel that best denoise a joint (0-4): after k passes white noise keeps
// C(4k, 2k) / 16^k of its mean square and the kernel's bias is k / 2 of the lag-1 second difference.
int best_passes(const JointSpectrum& s, double& error2) {
  static const double keep[5] = {1.0, 6.0 / 16, 70.0 / 256, 924.0 / 4096, 12870.0 / 65536};
  int best = 0;
  error2 = s.noise2;
  for (int k = 1; k <= 4; ++k) {
    const double e = keep[k] * s.noise2 + 0.25 * k * k * s.curve2;
    if (e < error2) error2 = e, best = k;
  }
  return best;
}

}  // namespace

std::vector<double> rotation_noise(const MotionClip& m) {
  std::vector<double> noise(24, 0.0);
  const std::vector<JointSpectrum> s = joint_spectra(m);
  for (int j = 0; j < 24; ++j) noise[size_t(j)] = std::sqrt(s[size_t(j)].noise2);
  return noise;
}

MotionClip denoised_input(const MotionClip& m, std::vector<double>* error2) {
  const std::vector<JointSpectrum> spectra = joint_spectra(m);
  MotionClip out = m;
  if (error2) error2->assign(24, 0.0);
  for (int j = 0; j < 24; ++j) {
    double e2 = spectra[size_t(j)].noise2;
    const int passes = best_passes(spectra[size_t(j)], e2);
    if (error2) (*error2)[size_t(j)] = e2;
    for (int p = 0; p < passes; ++p) {
      const MotionClip before = out;
      for (uint32_t t = 0; t < m.frames; ++t) {
        // In the tangent space at this frame: the mean of the turns to its neighbours, half weight each.
        const Rot here = rotation(before, t, j);
        const Rot prev = rotation(before, t > 0 ? t - 1 : t, j), next = rotation(before, t + 1 < m.frames ? t + 1 : t, j);
        const std::array<float, 3> a = turn_between(here, prev), b = turn_between(here, next);
        const std::array<float, 3> mean{(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2};
        const Rot R = along(here, mean, 0.5);
        rot::matrix_to_axis_angle(R.data(), &out.poses[size_t(t) * 72 + 3 * j]);
        if (j == 0)
          for (int k = 0; k < 3; ++k) {
            const float x = before.trans[size_t(t) * 3 + k];
            const float xp = before.trans[size_t(t > 0 ? t - 1 : t) * 3 + k];
            const float xn = before.trans[size_t(t + 1 < m.frames ? t + 1 : t) * 3 + k];
            out.trans[size_t(t) * 3 + k] = 0.25f * xp + 0.5f * x + 0.25f * xn;
          }
      }
    }
  }
  return out;
}

std::vector<float> fallback_weights(const MotionClip& in, const MotionClip& rect, const RectifyGuard& g) {
  check_pair(in, rect);
  if (!(g.smooth_s >= 0)) VMP_FAIL("rectify guard: smooth_s must be >= 0");
  const uint32_t T = in.frames;
  std::vector<float> w(size_t(T) * 24, 0.f);
  if (!g.enabled || T == 0) return w;
  const std::vector<JointSpectrum> spectra = joint_spectra(in);
  std::vector<double> fallback_error2(24);
  for (int j = 0; j < 24; ++j) best_passes(spectra[size_t(j)], fallback_error2[size_t(j)]);
  std::vector<double> gap2(size_t(T) * 24);
  for (uint32_t t = 0; t < T; ++t)
    for (int j = 0; j < 24; ++j) {
      const double d = length(turn_between(rotation(rect, t, j), rotation(in, t, j)));
      gap2[size_t(t) * 24 + j] = d * d;
    }
  // The gap's mean square about each frame is the reconstruction's own error (squared) plus the input's
  // noise; the fallback's share is that error over the sum of it and the fallback's own, as when two
  // independent estimates are combined.
  const int k = in.fps > 0 ? int(std::lround(g.smooth_s * in.fps)) : 0;
  for (int j = 0; j < 24; ++j) {
    const double n2 = spectra[size_t(j)].noise2, f2 = fallback_error2[size_t(j)];
    for (uint32_t t = 0; t < T; ++t) {
      double sum = 0;
      int count = 0;
      for (int d = -k; d <= k; ++d) {
        const int s = int(t) + d;
        if (s < 0 || s >= int(T)) continue;
        sum += gap2[size_t(s) * 24 + j], ++count;
      }
      const double own2 = std::max(0.0, sum / count - n2);
      w[size_t(t) * 24 + j] = own2 + f2 > 1e-12 ? float(own2 / (own2 + f2)) : 0.f;
    }
  }
  return w;
}

std::vector<float> prior_residual_deg(const MotionClip& in, const MotionClip& rect) {
  check_pair(in, rect);
  std::vector<float> r(in.frames);
  for (uint32_t t = 0; t < in.frames; ++t) {
    double sum = 0;
    for (int j = 0; j < 24; ++j) {
      const double d = length(turn_between(rotation(rect, t, j), rotation(in, t, j)));
      sum += d * d;
    }
    r[t] = float(std::sqrt(sum / 24) * 180 / M_PI);
  }
  return r;
}

MotionClip blend_towards_input(const MotionClip& in, const MotionClip& rect, const std::vector<float>& w) {
  check_pair(in, rect);
  if (w.size() != size_t(in.frames) * 24) VMP_FAIL("rectify guard: one weight per frame and joint is needed");
  MotionClip out = rect;
  for (uint32_t t = 0; t < in.frames; ++t) {
    for (int j = 0; j < 24; ++j) {
      const float s = w[size_t(t) * 24 + j];
      if (s <= 0) continue;
      const Rot A = rotation(rect, t, j);
      const Rot R = along(A, turn_between(A, rotation(in, t, j)), s);
      rot::matrix_to_axis_angle(R.data(), &out.poses[size_t(t) * 72 + 3 * j]);
    }
    const float s = w[size_t(t) * 24];
    for (int k = 0; k < 3; ++k)
      out.trans[size_t(t) * 3 + k] = (1 - s) * rect.trans[size_t(t) * 3 + k] + s * in.trans[size_t(t) * 3 + k];
  }
  return out;
}

}  // namespace vmp
