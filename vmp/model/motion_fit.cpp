// SPDX-License-Identifier: MIT
#include "vmp/model/motion_fit.h"

#include <algorithm>
#include <cmath>

#include "engine/error.h"
#include "vmp/math/rotations.h"
#include "vmp/math/spd_solve.h"
#include "vmp/model/latent_basis.h"
#include "vmp/motion/clips.h"
#include "vmp/motion/posed_joints.h"

namespace vmp {

namespace {

constexpr uint32_t kAttempts = 4;  // Levenberg-Marquardt tries a step this often, more damped each time

// Rows [length, 157] as residuals [length, kMotionFitResiduals], posed on `shape` (the target's betas).
std::vector<double> residuals_of(const RestJoints& rest, const float* rows, uint32_t length, const float* shape,
                                 double rotation_scale) {
  std::vector<double> r(size_t(length) * kMotionFitResiduals);
  std::vector<float> row(kMotionFeatures);
  for (uint32_t t = 0; t < length; ++t) {
    std::copy(rows + size_t(t) * kMotionFeatures, rows + size_t(t + 1) * kMotionFeatures, row.begin());
    std::copy(shape, shape + 10, row.begin() + 147);
    double J[72];
    geo::Mat G[24];
    geo::Vec X[24];
    pose_bones(rest, row.data(), J, G, X);
    double* out = &r[size_t(t) * kMotionFitResiduals];
    for (int j = 1; j < 24; ++j)
      for (int i = 0; i < 3; ++i) out[3 * (j - 1) + i] = X[j][i] - X[0][i];
    for (int i = 0; i < 3; ++i) out[69 + i] = row[i];
    for (int j = 0; j < 24; ++j) {
      float R[9];
      rot::rot6d_to_matrix(&row[3 + 6 * j], R);
      for (int i = 0; i < 9; ++i) out[72 + 9 * j + i] = rotation_scale * R[i];
    }
  }
  return r;
}

struct WindowFit {
  uint32_t length = 0;
  std::vector<float> mu;
  std::vector<double> target, now;  // residual rows of the target and of the current decode
  std::vector<double> Jt;           // the Jacobian along the K directions, transposed: [K, residuals]
  double loss = 0, damping = 0;
};

// The windows of a fit, the directions, and decodes of latents as residual rows.
class MotionFitProblem {
 public:
  MotionFitProblem(Model& model, const std::vector<float>& target, const Clips& clips, const std::vector<float>& mu,
                   const MotionFitOptions& o)
      : model_(model), target_(target), o_(o), n_(clips.count), W_(clips.frames) {
    const BodyModel* body = model.body();
    if (!body) VMP_FAIL("fitting the prior's latent to a motion needs the model's body");
    if (!n_ || mu.size() % n_ || target.size() != size_t(n_) * W_ * kMotionFeatures ||
        (!clips.lengths.empty() && clips.lengths.size() != n_))
      VMP_FAIL("fit_motion_latents: the latents and the target motion do not match the clips");
    basis_ = latent_basis(model, uint32_t(mu.size() / n_), o.every_axis, "fit_motion_latents");
    rest_ = rest_joints_linear(*body);
    rotation_scale_ = std::sqrt(double(o.rotation_weight));
    const uint32_t Z = basis_.Z;
    fit_.resize(n_);
    for (uint32_t b = 0; b < n_; ++b) {
      WindowFit& f = fit_[b];
      f.length = clips.lengths.empty() ? W_ : clips.lengths[b];
      if (f.length == 0 || f.length > W_) VMP_FAIL("fit_motion_latents: a window's length is not 1..frames");
      f.mu.assign(mu.begin() + long(size_t(b) * Z), mu.begin() + long(size_t(b + 1) * Z));
      f.target = residuals_of(rest_, &target[size_t(b) * W_ * kMotionFeatures], f.length, shape_of(b), rotation_scale_);
      f.damping = o.damping;
    }
    std::vector<uint32_t> every(n_);
    std::vector<const std::vector<float>*> mus;
    for (uint32_t b = 0; b < n_; ++b) every[b] = b, mus.push_back(&fit_[b].mu);
    std::vector<std::vector<double>> now = decode_residuals(every, mus);
    for (uint32_t b = 0; b < n_; ++b) {
      fit_[b].now = std::move(now[b]);
      fit_[b].loss = loss_of(fit_[b].now, b, fit_[b].mu);
    }
  }

  // One Gauss-Newton step of every window (Levenberg-Marquardt: a step is taken where it lowers the window's
  // loss, else tried again more damped). The Jacobian by forward differences on the steps `fresh` asks for, else
  // the last one as Broyden's secant updates left it.
  void step(bool fresh) {
    const uint32_t K = basis_.K, n = n_;
    if (fresh) jacobians();

    // Each window's normal equations in the K directions: (1/T) J^T J + latent_weight I, (1/T) J^T r + latent_weight D z.
    std::vector<std::vector<double>> H(n), g(n);
    for (uint32_t b = 0; b < n; ++b) {
      const WindowFit& f = fit_[b];
      const size_t R = f.now.size();
      const std::vector<double>& Jt = f.Jt;
      H[b].assign(size_t(K) * K, 0.0);
      g[b].assign(K, 0.0);
      for (uint32_t i = 0; i < K; ++i) {
        for (uint32_t j = i; j < K; ++j) {
          double s = 0;
          for (size_t r = 0; r < R; ++r) s += Jt[i * R + r] * Jt[j * R + r];
          H[b][size_t(i) * K + j] = H[b][size_t(j) * K + i] = s / f.length;
        }
        double s = 0;
        for (size_t r = 0; r < R; ++r) s += Jt[i * R + r] * (f.now[r] - f.target[r]);
        g[b][i] = s / f.length;
      }
      const std::vector<double> z(f.mu.begin(), f.mu.end());
      for (uint32_t i = 0; i < K; ++i) {
        H[b][size_t(i) * K + i] += o_.latent_weight;
        g[b][i] += o_.latent_weight * basis_.along(i, z);
      }
    }
    std::vector<uint32_t> pending(n);
    for (uint32_t b = 0; b < n; ++b) pending[b] = b;
    for (uint32_t attempt = 0; attempt < kAttempts && !pending.empty(); ++attempt) {
      std::vector<std::vector<float>> trial;
      std::vector<std::vector<double>> steps;
      std::vector<uint32_t> solved;
      for (uint32_t b : pending) {
        std::vector<double> A = H[b], d(K);
        for (uint32_t i = 0; i < K; ++i) A[size_t(i) * K + i] += fit_[b].damping * H[b][size_t(i) * K + i] + 1e-9, d[i] = -g[b][i];
        if (!solve_spd(A, d, K)) continue;
        trial.push_back(basis_.moved(fit_[b].mu, d.data()));
        steps.push_back(std::move(d));
        solved.push_back(b);
      }
      if (solved.empty()) break;
      std::vector<const std::vector<float>*> tm;
      for (const auto& m : trial) tm.push_back(&m);
      std::vector<std::vector<double>> now = decode_residuals(solved, tm);
      std::vector<uint32_t> still;
      for (size_t i = 0; i < solved.size(); ++i) {
        WindowFit& f = fit_[solved[i]];
        if (o_.jacobian_every > 1) secant_update(f, steps[i], now[i]);
        const double loss = loss_of(now[i], solved[i], trial[i]);
        if (loss < f.loss) {
          f.mu = std::move(trial[i]), f.now = std::move(now[i]), f.loss = loss;
          f.damping /= 3;
        } else {
          f.damping *= 4;
          still.push_back(solved[i]);
        }
      }
      pending = std::move(still);
    }
  }

  const std::vector<WindowFit>& windows() const { return fit_; }

 private:
  // Every window's Jacobian along the K directions by forward differences, all of them in one batch.
  void jacobians() {
    const uint32_t K = basis_.K, n = n_;
    const double h = o_.step;
    std::vector<uint32_t> which;
    std::vector<std::vector<float>> perturbed;
    perturbed.reserve(size_t(n) * K);
    for (uint32_t b = 0; b < n; ++b)
      for (uint32_t i = 0; i < K; ++i) {
        std::vector<double> e(K, 0.0);
        e[i] = h;
        perturbed.push_back(basis_.moved(fit_[b].mu, e.data()));
        which.push_back(b);
      }
    std::vector<const std::vector<float>*> mus;
    for (const auto& m : perturbed) mus.push_back(&m);
    const std::vector<std::vector<double>> there = decode_residuals(which, mus);
    for (uint32_t b = 0; b < n; ++b) {
      WindowFit& f = fit_[b];
      const size_t R = f.now.size();
      f.Jt.assign(size_t(K) * R, 0.0);
      for (uint32_t i = 0; i < K; ++i)
        for (size_t r = 0; r < R; ++r) f.Jt[i * R + r] = (there[size_t(b) * K + i][r] - f.now[r]) / h;
    }
  }

  // Broyden's rank-one update: the Jacobian made to carry the current point's residuals to a trial's
  // (`moved` the step in the K directions, `there` the trial's residual rows), whether the trial is taken or not.
  static void secant_update(WindowFit& f, const std::vector<double>& moved, const std::vector<double>& there) {
    const size_t K = moved.size(), R = f.now.size();
    double norm = 0;
    for (double d : moved) norm += d * d;
    if (!(norm > 0)) return;
    std::vector<double> miss(R);
    for (size_t r = 0; r < R; ++r) {
      double predicted = 0;
      for (size_t i = 0; i < K; ++i) predicted += f.Jt[i * R + r] * moved[i];
      miss[r] = there[r] - f.now[r] - predicted;
    }
    for (size_t i = 0; i < K; ++i)
      for (size_t r = 0; r < R; ++r) f.Jt[i * R + r] += moved[i] * miss[r] / norm;
  }

  const float* shape_of(uint32_t b) const { return &target_[size_t(b) * W_ * kMotionFeatures + 147]; }

  // The residual rows of latents `mus` (one per entry of `which`, a window's index), decoded in one batch.
  std::vector<std::vector<double>> decode_residuals(const std::vector<uint32_t>& which,
                                                    const std::vector<const std::vector<float>*>& mus) {
    std::vector<float> all;
    std::vector<uint32_t> lengths;
    for (size_t i = 0; i < which.size(); ++i) {
      all.insert(all.end(), mus[i]->begin(), mus[i]->end());
      lengths.push_back(fit_[which[i]].length);
    }
    // The trials of the windows still pending are decoded on the stage of one latent a window.
    const std::vector<float> motion = model_.decode(all, Clips{uint32_t(which.size()), W_, lengths}, n_);
    std::vector<std::vector<double>> out;
    for (size_t i = 0; i < which.size(); ++i)
      out.push_back(residuals_of(rest_, &motion[i * W_ * kMotionFeatures], lengths[i], shape_of(which[i]), rotation_scale_));
    return out;
  }

  // (1/T) sum_t |r_t - r_t(target)|^2 + latent_weight |z|^2 of window b.
  double loss_of(const std::vector<double>& now, uint32_t b, const std::vector<float>& mu) const {
    const WindowFit& f = fit_[b];
    double sum = 0, prior = 0;
    for (size_t i = 0; i < now.size(); ++i) sum += (now[i] - f.target[i]) * (now[i] - f.target[i]);
    for (float z : mu) prior += double(z) * z;
    return sum / f.length + o_.latent_weight * prior;
  }

  Model& model_;
  const std::vector<float>& target_;
  const MotionFitOptions& o_;
  uint32_t n_, W_;
  LatentBasis basis_;
  RestJoints rest_;
  double rotation_scale_ = 0;
  std::vector<WindowFit> fit_;
};

}  // namespace

void fit_motion_latents(Model& model, const std::vector<float>& target, const Clips& clips, std::vector<float>& mu,
                        const MotionFitOptions& o) {
  if (o.iterations == 0) return;
  MotionFitProblem problem(model, target, clips, mu, o);
  const uint32_t every = std::max(1u, o.jacobian_every);
  for (uint32_t it = 0; it < o.iterations; ++it) problem.step(it % every == 0);
  const uint32_t Z = uint32_t(mu.size() / clips.count);
  for (uint32_t b = 0; b < clips.count; ++b) {
    const std::vector<float>& m = problem.windows()[b].mu;
    std::copy(m.begin(), m.end(), mu.begin() + long(size_t(b) * Z));
  }
}

std::vector<double> motion_fit_objective(Model& model, const std::vector<float>& target, const Clips& clips,
                                         const std::vector<float>& mu, const MotionFitOptions& o) {
  const MotionFitProblem problem(model, target, clips, mu, o);
  std::vector<double> loss;
  for (const WindowFit& f : problem.windows()) loss.push_back(f.loss);
  return loss;
}

}  // namespace vmp
