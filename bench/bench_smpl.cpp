// SPDX-License-Identifier: MIT
// The SMPL layer (6D -> vertices) at batch 1, 16 and 256 frames. Memory-bound (posedirs alone is
// 17 MB per pass): GB/s beside the shader-copy ceiling.
#include <cstdio>
#include <random>
#include <string>

#include "bench/entries.h"
#include "kernels/smpl.h"

namespace bench {

void bench_smpl(Session& session) {
  engine::Device& dev = session.device();
  const uint32_t V = 6890, S = 10;
  const std::vector<uint32_t> batches = session.tiny() ? std::vector<uint32_t>{1, 16} : std::vector<uint32_t>{1, 16, 256};
  bool any = false;
  for (uint32_t b : batches) any |= session.wants("smpl 6D->vertices batch " + std::to_string(b));
  if (!any) return;
  session.section("stages: SMPL body layer, V=6890 (memory-bound; ratio to the shader-copy ceiling)");
  // A random body of SMPL's sizes: the real model is licensed and cannot ship.
  kernels::SmplArrays body;
  body.V = V;
  body.S = S;
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  body.v_template = random_floats(size_t(V) * 3, 2);
  body.shapedirs = random_floats(size_t(V) * 3 * S, 3);
  body.posedirs = random_floats(size_t(V) * 3 * 207, 4);
  for (float& x : body.posedirs) x *= 1e-3f;
  body.J_regressor.assign(size_t(24) * V, 1.f / V);
  body.weights.resize(size_t(V) * 24);
  for (uint32_t v = 0; v < V; ++v) {
    float sum = 0;
    for (int j = 0; j < 24; ++j) sum += body.weights[v * 24 + j] = u(rng);
    for (int j = 0; j < 24; ++j) body.weights[v * 24 + j] /= sum;
  }
  body.parents = {-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21};
  kernels::Gemm gemm(dev);
  for (uint32_t F : batches) {
    const std::string name = "smpl 6D->vertices batch " + std::to_string(F);
    if (!session.wants(name)) continue;
    kernels::SmplLayer layer(dev, gemm, body, F);
    const auto d6 = random_floats(size_t(F) * 24 * 6, 5), trans = random_floats(size_t(F) * 3, 7);
    auto betas = random_floats(size_t(F) * kernels::round_up4(S), 6);
    engine::Buffer b6(dev, d6.size() * 4), bb(dev, betas.size() * 4), bt(dev, trans.size() * 4);
    dev.upload(b6, 0, d6.data(), d6.size() * 4);
    dev.upload(bb, 0, betas.data(), betas.size() * 4);
    dev.upload(bt, 0, trans.data(), trans.size() * 4);
    auto rec = [&](engine::Stream& s) { layer.record(s, F, kernels::RotationInput::rot6d, b6.all(), bb.all(), bt.all()); };
    Row r{name, "stages", {}, layer.bytes(F), true};
    {
      engine::Stream check(dev);
      rec(check);
      check.submit_and_wait();
      // Verify the first frame (and the last) against the double-precision reference.
      std::vector<float> got(size_t(F) * V * 3);
      dev.download(layer.vertices(), 0, got.data(), got.size() * 4);
      std::vector<float> R(24 * 9), want(size_t(V) * 3), joints(72), sample;
      std::vector<float> want_all;
      for (uint32_t f : {0u, F - 1}) {
        for (int j = 0; j < 24; ++j) kernels::rot6d_to_matrix(&d6[(f * 24 + j) * 6], &R[j * 9]);
        kernels::smpl_ref(body, 1, R.data(), &betas[f * kernels::round_up4(S)], &trans[3 * f], want.data(), joints.data());
        sample.insert(sample.end(), got.begin() + size_t(f) * V * 3, got.begin() + size_t(f + 1) * V * 3);
        want_all.insert(want_all.end(), want.begin(), want.end());
      }
      session.verify(r, sample, want_all, 1e-4f);
    }
    if (r.ok) r.timing = time_work(dev, session.repeat(), rec);
    const double fps = r.ok ? F * 1000.0 / r.timing.best_estimate_ms() : 0;
    session.emit(std::move(r));
    if (fps > 0) std::printf("  %-48s   %.1f frames/s\n", "", fps);
  }
}

}  // namespace bench
