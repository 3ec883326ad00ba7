// SPDX-License-Identifier: MIT
#include "vmp/motion/metrics.h"

#include <cmath>

#include "engine/error.h"
#include "vmp/math/geometry.h"

namespace vmp {

namespace {

void check(const std::vector<float>& a, const std::vector<float>& b, size_t frames, size_t points) {
  if (a.size() != frames * points * 3 || b.size() != a.size())
    VMP_FAIL("metrics: both sequences must hold frames x points x 3 values");
}

double dist(const float* a, const float* b) {
  const double x = a[0] - b[0], y = a[1] - b[1], z = a[2] - b[2];
  return std::sqrt(x * x + y * y + z * z);
}

}  // namespace

std::vector<float> root_aligned(const std::vector<float>& x, size_t frames, size_t points, const std::vector<int>& root) {
  std::vector<float> out = x;
  if (root.empty()) return out;
  for (size_t t = 0; t < frames; ++t) {
    double c[3] = {0, 0, 0};
    for (int r : root)
      for (int k = 0; k < 3; ++k) c[k] += x[(t * points + size_t(r)) * 3 + k] / double(root.size());
    for (size_t p = 0; p < points; ++p)
      for (int k = 0; k < 3; ++k) out[(t * points + p) * 3 + k] = float(x[(t * points + p) * 3 + k] - c[k]);
  }
  return out;
}

double mean_distance(const std::vector<float>& pred, const std::vector<float>& gt, size_t frames, size_t points) {
  check(pred, gt, frames, points);
  double s = 0;
  for (size_t i = 0; i < frames * points; ++i) s += dist(&pred[3 * i], &gt[3 * i]);
  return frames * points > 0 ? s / double(frames * points) : 0;
}

double pa_mpjpe(const std::vector<float>& pred, const std::vector<float>& gt, size_t frames, size_t points) {
  check(pred, gt, frames, points);
  double total = 0;
  for (size_t t = 0; t < frames; ++t) {
    const float* P = &pred[t * points * 3];
    const float* G = &gt[t * points * 3];
    geo::Vec m1(0), m2(0);
    for (size_t p = 0; p < points; ++p) m1 += geo::vec3(P + 3 * p), m2 += geo::vec3(G + 3 * p);
    m1 /= double(points), m2 /= double(points);
    std::vector<geo::Vec> a(points), b(points);
    double var1 = 0;
    for (size_t p = 0; p < points; ++p) {
      a[p] = geo::vec3(P + 3 * p) - m1;
      b[p] = geo::vec3(G + 3 * p) - m2;
      var1 += glm::dot(a[p], a[p]);
    }
    const geo::Mat R = geo::best_rotation(a, b);
    double trace = 0;  // tr(R K) with K = sum a b^T, i.e. sum of b . (R a)
    for (size_t p = 0; p < points; ++p) trace += glm::dot(b[p], R * a[p]);
    const double scale = var1 > 0 ? trace / var1 : 0;
    for (size_t p = 0; p < points; ++p) total += glm::distance(scale * (R * a[p]), b[p]);
  }
  return frames * points > 0 ? total / double(frames * points) : 0;
}

double accel_error(const std::vector<float>& pred, const std::vector<float>& gt, size_t frames, size_t points) {
  check(pred, gt, frames, points);
  if (frames < 3) return 0;
  double s = 0;
  for (size_t t = 1; t + 1 < frames; ++t)
    for (size_t p = 0; p < points; ++p) {
      double d2 = 0;
      for (int k = 0; k < 3; ++k) {
        auto acc = [&](const std::vector<float>& x) {
          return double(x[((t - 1) * points + p) * 3 + k]) - 2.0 * x[(t * points + p) * 3 + k] + x[((t + 1) * points + p) * 3 + k];
        };
        const double d = acc(pred) - acc(gt);
        d2 += d * d;
      }
      s += std::sqrt(d2);
    }
  return s / double((frames - 2) * points);
}

double accel(const std::vector<float>& x, size_t frames, size_t points) {
  return accel_error(x, std::vector<float>(x.size(), 0.f), frames, points);
}

double apd(const std::vector<std::vector<float>>& samples) {
  const size_t K = samples.size();
  if (K < 2) return 0;
  double s = 0;
  for (size_t a = 0; a < K; ++a)
    for (size_t b = a + 1; b < K; ++b) {
      if (samples[a].size() != samples[b].size()) VMP_FAIL("apd: the samples differ in size");
      double d2 = 0;
      for (size_t i = 0; i < samples[a].size(); ++i) d2 += double(samples[a][i] - samples[b][i]) * (samples[a][i] - samples[b][i]);
      s += std::sqrt(d2);
    }
  return s / double(K * (K - 1) / 2);
}

}  // namespace vmp
