// SPDX-License-Identifier: MIT
// The SMPL layer (6D -> vertices) at batch 1, 16 and 256 frames. Memory-bound (posedirs alone is
// 17 MB per pass): GB/s beside the shader-copy ceiling.
#include <cstdio>
#include <string>

#include "bench/entries.h"
#include "kernels/smpl.h"
#include "vmp/body/synthetic_body.h"

namespace bench {

void bench_smpl(Session& session) {
  engine::Device& dev = session.device();
  const uint32_t V = 6890, S = 10;
  const std::vector<uint32_t> batches = session.tiny() ? std::vector<uint32_t>{1, 16} : std::vector<uint32_t>{1, 16, 256};
  bool any = false;
  for (uint32_t b : batches) any |= session.wants("smpl 6D->vertices batch " + std::to_string(b));
  if (!any) return;
  session.section("stages: SMPL body layer on the synthetic body, V=6890 (memory-bound; ratio to the shader-copy ceiling)");
  // The synthetic stand-in: SMPL's sizes (the real model is licensed and cannot ship).
  const vmp::SyntheticBody synthetic = vmp::make_synthetic_body();
  const kernels::SmplArrays& body = synthetic.model.arrays;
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
    r.items = F, r.item_unit = "frames";
    session.emit(std::move(r));
    if (fps > 0) std::printf("  %-48s   %.1f frames/s\n", "", fps);
  }
}

}  // namespace bench
