// SPDX-License-Identifier: MIT
#include "vmp/capture/image_point_fit.h"

#include <algorithm>
#include <cmath>

#include "engine/error.h"
#include "vmp/landmarks/landmark_features.h"
#include "vmp/math/geometry.h"
#include "vmp/math/rotations.h"
#include "vmp/math/spd_solve.h"
#include "vmp/model/latent_basis.h"
#include "vmp/motion/clips.h"

namespace vmp {

// vmp/reference/body_landmarks.py's LANDMARKS, in BlazePose's order: bone, anchor joint, offset.
const BodyLandmark kBodyLandmarkPlaces[33] = {
    {15, 15, {0.0f, 0.07f, 0.10f}},     {15, 15, {0.015f, 0.10f, 0.085f}}, {15, 15, {0.033f, 0.10f, 0.08f}},
    {15, 15, {0.05f, 0.10f, 0.07f}},    {15, 15, {-0.015f, 0.10f, 0.085f}}, {15, 15, {-0.033f, 0.10f, 0.08f}},
    {15, 15, {-0.05f, 0.10f, 0.07f}},   {15, 15, {0.08f, 0.08f, 0.0f}},     {15, 15, {-0.08f, 0.08f, 0.0f}},
    {15, 15, {0.025f, 0.03f, 0.09f}},   {15, 15, {-0.025f, 0.03f, 0.09f}},  {16, 16, {0, 0, 0}},
    {17, 17, {0, 0, 0}},                {18, 18, {0, 0, 0}},                {19, 19, {0, 0, 0}},
    {20, 20, {0, 0, 0}},                {21, 21, {0, 0, 0}},                {20, 20, {0.10f, 0.0f, -0.03f}},
    {21, 21, {-0.10f, 0.0f, -0.03f}},   {20, 20, {0.11f, 0.0f, 0.03f}},     {21, 21, {-0.11f, 0.0f, 0.03f}},
    {20, 20, {0.06f, -0.01f, 0.05f}},   {21, 21, {-0.06f, -0.01f, 0.05f}},  {0, 1, {0, 0, 0}},
    {0, 2, {0, 0, 0}},                  {4, 4, {0, 0, 0}},                  {5, 5, {0, 0, 0}},
    {7, 7, {0, 0, 0}},                  {8, 8, {0, 0, 0}},                  {7, 7, {0.0f, -0.06f, -0.06f}},
    {8, 8, {0.0f, -0.06f, -0.06f}},     {10, 10, {0.0f, -0.01f, 0.08f}},    {11, 11, {0.0f, -0.01f, 0.08f}},
};

namespace {

constexpr uint32_t kFirst = 11, kCount = 22;  // the body points: shoulders to toes (the face is left out)
constexpr uint32_t kAttempts = 4;             // Levenberg-Marquardt tries a step this often, more damped each time

struct ClipFit {
  uint32_t length = 0;
  std::vector<float> mu0, mu;
  geo::Mat R{1.0};
  std::vector<double> cam0, cam;       // [length, 3]: the lifter's, the current
  std::vector<double> points, pelvis;  // [length, kCount, 3], [length, 3]: the current state posed
  double loss = 0, damping = 0;
};

// The latents `mus` [n, d], each turned by its rotation, decoded (on the generator's stage of at least `batch`
// latents: Model::decode) and posed: points [n][length, kCount, 3] and the rest pelvis [n][length, 3].
void decode_points(Model& model, const RestJoints& rest, const std::vector<float>& mus, const std::vector<geo::Mat>& turns,
                   const std::vector<uint32_t>& lengths, uint32_t frames, uint32_t batch,
                   std::vector<std::vector<double>>& points, std::vector<std::vector<double>>& pelvis) {
  const uint32_t n = uint32_t(turns.size());
  const Clips c{n, frames, lengths};
  std::vector<float> motion = model.decode(mus, c, batch);
  std::vector<float> orient(size_t(n) * 6);
  for (uint32_t b = 0; b < n; ++b) {
    float R[9];
    geo::to_rows(turns[b], R);
    rot::matrix_to_rot6d(R, &orient[size_t(b) * 6]);
  }
  to_camera(motion, orient, c);
  points.assign(n, {});
  pelvis.assign(n, {});
  for (uint32_t b = 0; b < n; ++b) {
    points[b].resize(size_t(lengths[b]) * kCount * 3);
    pelvis[b].resize(size_t(lengths[b]) * 3);
    for (uint32_t t = 0; t < lengths[b]; ++t)
      landmarks_on_body(rest, &motion[(size_t(b) * frames + t) * kMotionFeatures], kFirst, kCount,
                        &points[b][size_t(t) * kCount * 3], &pelvis[b][size_t(t) * 3]);
  }
}

// BlazePose's point k of frame t in clip b's features: its box coordinates and visibility.
struct Seen {
  const float* features;
  uint32_t frames;
  const float* at(uint32_t b, uint32_t t, uint32_t k) const {
    return &features[(size_t(b) * frames + t) * landmarks::kBodyLandmarks * landmarks::kLandmarkFeatures +
                     size_t(kFirst + k) * landmarks::kLandmarkFeatures];
  }
};

double loss_of(const ClipFit& f, const std::vector<double>& points, const std::vector<double>& cam, const std::vector<float>& mu,
               const Seen& seen, uint32_t b, const ImagePointFitOptions& o) {
  const double s2 = double(o.scale) * o.scale;
  double sum = 0;
  for (uint32_t t = 0; t < f.length; ++t)
    for (uint32_t k = 0; k < kCount; ++k) {
      const float* q = seen.at(b, t, k);
      const double* p = &points[(size_t(t) * kCount + k) * 3];
      const double ex = cam[3 * t] * (p[0] + cam[3 * t + 1]) - q[0], ey = cam[3 * t] * (p[1] + cam[3 * t + 2]) - q[1];
      const double r2 = ex * ex + ey * ey;
      sum += q[5] * r2 / (r2 + s2);
    }
  double prior = 0, moved = 0;
  for (size_t i = 0; i < mu.size(); ++i) prior += double(mu[i] - f.mu0[i]) * double(mu[i] - f.mu0[i]);
  for (size_t i = 0; i < cam.size(); ++i) moved += (cam[i] - f.cam0[i]) * (cam[i] - f.cam0[i]);
  return (sum + o.camera_weight * moved) / f.length + o.latent_weight * prior;
}

}  // namespace

void landmarks_on_body(const RestJoints& rest, const float* motion, uint32_t first, uint32_t count, double* points,
                       double* pelvis) {
  double J[72];
  geo::Mat G[24];
  geo::Vec X[24];
  pose_bones(rest, motion, J, G, X);
  for (uint32_t k = 0; k < count; ++k) {
    const BodyLandmark& l = kBodyLandmarkPlaces[first + k];
    geo::Vec local;
    for (int i = 0; i < 3; ++i) local[i] = J[3 * l.anchor + i] + l.offset[i] - J[3 * l.bone + i];
    const geo::Vec q = X[l.bone] + G[l.bone] * local;
    for (int i = 0; i < 3; ++i) points[3 * k + i] = q[i];
  }
  for (int i = 0; i < 3; ++i) pelvis[i] = J[i];
}

void fit_image_points(Model& model, const std::vector<float>& features, const Clips& clips, std::vector<float>& mu,
                      std::vector<float>& orient, std::vector<float>& cam, const ImagePointFitOptions& o) {
  if (o.iterations == 0) return;
  const BodyModel* body = model.body();
  if (!body) VMP_FAIL("fitting to the image points needs the model's body");
  const uint32_t n = clips.count, W = clips.frames;
  constexpr size_t F = landmarks::kBodyLandmarks * landmarks::kLandmarkFeatures;
  if (!n || mu.size() % n || orient.size() != size_t(n) * 6 || cam.size() != size_t(n) * W * 3 ||
      features.size() != size_t(n) * W * F)
    VMP_FAIL("fit_image_points: the latents, rotations, cameras and features do not match the clips");
  const uint32_t Z = uint32_t(mu.size() / n);
  const LatentBasis basis = latent_basis(model, Z, o.every_axis, "fit_image_points");
  const uint32_t K = basis.K;
  const RestJoints rest = rest_joints_linear(*body);
  const Seen seen{features.data(), W};
  const double s2 = double(o.scale) * o.scale, h = o.step;

  std::vector<ClipFit> fit(n);
  std::vector<float> all_mu;
  std::vector<geo::Mat> turns;
  std::vector<uint32_t> lengths;
  for (uint32_t b = 0; b < n; ++b) {
    ClipFit& f = fit[b];
    f.length = clips.lengths.empty() ? W : clips.lengths[b];
    f.mu0.assign(mu.begin() + long(size_t(b) * Z), mu.begin() + long(size_t(b + 1) * Z));
    f.mu = f.mu0;
    float R[9];
    rot::rot6d_to_matrix(&orient[size_t(b) * 6], R);
    f.R = geo::from_rows(R);
    f.cam.assign(cam.begin() + long(size_t(b) * W * 3), cam.begin() + long(size_t(b) * W * 3 + f.length * 3));
    f.cam0 = f.cam;
    f.damping = o.damping;
  }
  auto decode_states = [&](const std::vector<uint32_t>& which, const std::vector<const std::vector<float>*>& mus,
                           const std::vector<geo::Mat>& rs, std::vector<std::vector<double>>& P, std::vector<std::vector<double>>& J0) {
    all_mu.clear(), lengths.clear();
    for (size_t i = 0; i < which.size(); ++i) {
      all_mu.insert(all_mu.end(), mus[i]->begin(), mus[i]->end());
      lengths.push_back(fit[which[i]].length);
    }
    decode_points(model, rest, all_mu, rs, lengths, W, n, P, J0);
  };
  {
    std::vector<uint32_t> every(n);
    std::vector<const std::vector<float>*> mus;
    turns.clear();
    for (uint32_t b = 0; b < n; ++b) every[b] = b, mus.push_back(&fit[b].mu), turns.push_back(fit[b].R);
    std::vector<std::vector<double>> P, J0;
    decode_states(every, mus, turns, P, J0);
    for (uint32_t b = 0; b < n; ++b) {
      fit[b].points = std::move(P[b]), fit[b].pelvis = std::move(J0[b]);
      fit[b].loss = loss_of(fit[b], fit[b].points, fit[b].cam, fit[b].mu, seen, b, o);
    }
  }
  for (uint32_t it = 0; it < o.iterations; ++it) {
    // The latent's Jacobian: every clip's K directions in one batch.
    std::vector<uint32_t> which;
    std::vector<std::vector<float>> perturbed;
    perturbed.reserve(size_t(n) * K);
    turns.clear();
    for (uint32_t b = 0; b < n; ++b)
      for (uint32_t i = 0; i < K; ++i) {
        std::vector<double> e(K, 0.0);
        e[i] = h;
        perturbed.push_back(basis.moved(fit[b].mu, e.data()));
        which.push_back(b), turns.push_back(fit[b].R);
      }
    std::vector<const std::vector<float>*> mus;
    for (const auto& m : perturbed) mus.push_back(&m);
    std::vector<std::vector<double>> Pp, J0p;
    decode_states(which, mus, turns, Pp, J0p);

    // Each clip's normal equations: parameters [the latent (K directions), the turn (3), the camera per frame (3 T)].
    std::vector<std::vector<double>> H(n), g(n);
    for (uint32_t b = 0; b < n; ++b) {
      const ClipFit& f = fit[b];
      const uint32_t T = f.length, NP = K + 3 + 3 * T;
      H[b].assign(size_t(NP) * NP, 0.0);
      g[b].assign(NP, 0.0);
      std::vector<double> row(NP);
      std::vector<uint32_t> nonzero;
      for (uint32_t t = 0; t < T; ++t)
        for (uint32_t k = 0; k < kCount; ++k) {
          const float* q = seen.at(b, t, k);
          const double* p = &f.points[(size_t(t) * kCount + k) * 3];
          const double* c = &f.cam[3 * t];
          const double e[2] = {c[0] * (p[0] + c[1]) - q[0], c[0] * (p[1] + c[2]) - q[1]};
          const double r2 = e[0] * e[0] + e[1] * e[1];
          const double w = q[5] * s2 / ((r2 + s2) * (r2 + s2)) / T;  // the robust loss's weight (IRLS)
          const double Q[3] = {p[0] - f.pelvis[3 * t], p[1] - f.pelvis[3 * t + 1], p[2] - f.pelvis[3 * t + 2]};
          for (int axis = 0; axis < 2; ++axis) {
            std::fill(row.begin(), row.end(), 0.0);
            for (uint32_t i = 0; i < K; ++i) {
              const double there = Pp[size_t(b) * K + i][(size_t(t) * kCount + k) * 3 + axis];
              row[i] = c[0] * (there - p[axis]) / h;
            }
            // The turn, a small rotation w applied before the clip's: d p / d w_a = e_a x Q.
            if (axis == 0) row[K] = 0, row[K + 1] = c[0] * Q[2], row[K + 2] = -c[0] * Q[1];
            else row[K] = -c[0] * Q[2], row[K + 1] = 0, row[K + 2] = c[0] * Q[0];
            row[K + 3 + 3 * t] = p[axis] + c[1 + axis];
            row[K + 3 + 3 * t + 1 + axis] = c[0];
            nonzero.clear();
            for (uint32_t i = 0; i < NP; ++i)
              if (row[i] != 0.0) nonzero.push_back(i);
            for (uint32_t i : nonzero) {
              g[b][i] += w * row[i] * e[axis];
              for (uint32_t j : nonzero) H[b][size_t(i) * NP + j] += w * row[i] * row[j];
            }
          }
        }
      // The prior term along the directions (orthonormal: its Hessian is latent_weight I).
      std::vector<double> diff(Z);
      for (uint32_t c = 0; c < Z; ++c) diff[c] = double(f.mu[c]) - double(f.mu0[c]);
      for (uint32_t i = 0; i < K; ++i) {
        const double along = basis.along(i, diff);
        H[b][size_t(i) * NP + i] += o.latent_weight;
        g[b][i] += o.latent_weight * along;
      }
      for (uint32_t i = 0; i < 3 * T; ++i) {
        H[b][size_t(K + 3 + i) * NP + K + 3 + i] += double(o.camera_weight) / T;
        g[b][K + 3 + i] += double(o.camera_weight) / T * (f.cam[i] - f.cam0[i]);
      }
    }
    // Levenberg-Marquardt: a step is taken where it lowers the clip's loss, else tried again more damped.
    std::vector<uint32_t> pending(n);
    for (uint32_t b = 0; b < n; ++b) pending[b] = b;
    for (uint32_t attempt = 0; attempt < kAttempts && !pending.empty(); ++attempt) {
      std::vector<std::vector<float>> trial_mu;
      std::vector<geo::Mat> trial_R;
      std::vector<std::vector<double>> trial_cam;
      std::vector<uint32_t> solved;
      for (uint32_t b : pending) {
        const ClipFit& f = fit[b];
        const size_t NP = g[b].size();
        std::vector<double> A = H[b], d(NP);
        for (size_t i = 0; i < NP; ++i) A[i * NP + i] += f.damping * H[b][i * NP + i] + 1e-9, d[i] = -g[b][i];
        if (!solve_spd(A, d, NP)) continue;
        trial_mu.push_back(basis.moved(f.mu, d.data()));
        const float w[3] = {float(d[K]), float(d[K + 1]), float(d[K + 2])};
        float turn[9];
        rot::axis_angle_to_matrix(w, turn);
        trial_R.push_back(geo::from_rows(turn) * f.R);
        std::vector<double> c = f.cam;
        for (size_t i = 0; i < c.size(); ++i) c[i] += d[K + 3 + i];
        trial_cam.push_back(std::move(c));
        solved.push_back(b);
      }
      if (solved.empty()) break;
      std::vector<const std::vector<float>*> tm;
      for (const auto& m : trial_mu) tm.push_back(&m);
      std::vector<std::vector<double>> P, J0;
      decode_states(solved, tm, trial_R, P, J0);
      std::vector<uint32_t> still;
      for (size_t i = 0; i < solved.size(); ++i) {
        ClipFit& f = fit[solved[i]];
        const double loss = loss_of(f, P[i], trial_cam[i], trial_mu[i], seen, solved[i], o);
        if (loss < f.loss) {
          f.mu = std::move(trial_mu[i]), f.R = trial_R[i], f.cam = std::move(trial_cam[i]);
          f.points = std::move(P[i]), f.pelvis = std::move(J0[i]), f.loss = loss;
          f.damping /= 3;
        } else {
          f.damping *= 4;
          still.push_back(solved[i]);
        }
      }
      pending = std::move(still);
    }
  }
  for (uint32_t b = 0; b < n; ++b) {
    const ClipFit& f = fit[b];
    std::copy(f.mu.begin(), f.mu.end(), mu.begin() + long(size_t(b) * Z));
    float R[9];
    geo::to_rows(f.R, R);
    rot::matrix_to_rot6d(R, &orient[size_t(b) * 6]);
    for (uint32_t i = 0; i < f.length * 3; ++i) cam[size_t(b) * W * 3 + i] = float(f.cam[i]);
  }
}

}  // namespace vmp
