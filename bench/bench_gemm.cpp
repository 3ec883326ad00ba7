// SPDX-License-Identifier: MIT
#include <string>

#include "bench/entries.h"
#include "kernels/gemm.h"

namespace bench {

void bench_gemm(Session& session) {
  engine::Device& dev = session.device();
  const int repeat = session.repeat();
  struct Shape {
    uint32_t M, N, K;
  };
  // Transformer shapes (1024 tokens = 16 clips x 64 frames, width 256, ff 1024) and the square case;
  // tiny keeps the widths and takes 64 tokens.
  const uint32_t M = session.tiny() ? 64 : 1024;
  // Then the landmark lifter's own (vmp capture's default): one window and its mirror image, 2 x (32
  // frames + the cls token) = 66 tokens at width 128: the frame embedding (198 -> 128), attention's
  // in-projection, its out-projection and the feed-forward pair (ff 512).
  const Shape shapes[] = {{M, 256, 256}, {M, 768, 256}, {M, 1024, 256}, {M, 256, 1024}, {M, 1024, 1024},
                          {66, 128, 198}, {66, 384, 128}, {66, 128, 128}, {66, 512, 128}, {66, 128, 512}};
  kernels::Gemm gemm(dev);
  const std::string variant = gemm.variant() == kernels::Gemm::Variant::subgroup
                                  ? "subgroup-" + std::to_string(gemm.subgroup_size())
                                  : std::string("simple");
  session.section("kernels: GEMM, " + variant + " variant (compute-bound; ratio to the arithmetic ceiling)");
  for (const Shape& sh : shapes) {
    const std::string name = "linear M=" + std::to_string(sh.M) + " N=" + std::to_string(sh.N) + " K=" +
                             std::to_string(sh.K);
    if (!session.wants(name)) continue;
    // Activations rows are round_up4(K) floats apart, as the engine lays them out (the padding zero).
    const uint32_t lda = kernels::round_up4(sh.K);
    auto x = random_floats(size_t(sh.M) * lda, 3), w = random_floats(size_t(sh.N) * sh.K, 4), b = random_floats(sh.N, 5);
    for (size_t i = 0; i < x.size(); ++i)
      if (i % lda >= sh.K) x[i] = 0.f;
    engine::Buffer bx(dev, x.size() * 4, engine::MemoryKind::device, "x");
    engine::Buffer by(dev, size_t(sh.M) * sh.N * 4, engine::MemoryKind::device, "y");
    dev.upload(bx, 0, x.data(), x.size() * 4);
    kernels::Linear linear(dev, gemm, sh.K, sh.N, w.data(), b.data());
    auto rec = [&](engine::Stream& s) { linear.record(s, sh.M, bx.all(), by.all()); };

    kernels::GemmShape gs;
    gs.M = sh.M;
    gs.N = sh.N;
    gs.K = sh.K;
    Row r{name, "kernels", {}, kernels::Gemm::flops(gs), false};
    engine::Stream check(dev);
    rec(check);
    check.submit_and_wait();
    std::vector<float> got(size_t(sh.M) * sh.N), want(got.size());
    dev.download(by, 0, got.data(), got.size() * 4);
    const uint32_t zero[3] = {0, 0, 0};
    kernels::gemm_ref(gs, {x.data(), 0, lda, {0, 0, 0}}, {w.data(), 0, sh.K, {0, 0, 0}}, want.data(), 0, sh.N, zero,
                      b.data(), nullptr, {});
    session.verify(r, got, want, 1e-4f);
    if (r.ok) r.timing = time_work(dev, repeat, rec);
    session.emit(std::move(r));
  }
  const std::string nk_name = "gemm B[N,K] " + std::to_string(M) + "x1024x1024";
  if (session.wants(nk_name)) {
    // The same product with B in PyTorch's [N, K] layout, as attention's Q K^T uses it: for comparison.
    const uint32_t n = 1024;
    auto x = random_floats(size_t(M) * n, 6), w = random_floats(size_t(n) * n, 7);
    engine::Buffer bx(dev, x.size() * 4, engine::MemoryKind::device, "x");
    engine::Buffer bw(dev, w.size() * 4, engine::MemoryKind::device, "w");
    engine::Buffer by(dev, x.size() * 4, engine::MemoryKind::device, "y");
    dev.upload(bx, 0, x.data(), x.size() * 4);
    dev.upload(bw, 0, w.data(), w.size() * 4);
    kernels::GemmShape gs;
    gs.M = M;
    gs.N = gs.K = n;
    Row r{nk_name, "kernels", {}, kernels::Gemm::flops(gs), false};
    auto rec = [&](engine::Stream& s) {
      gemm.record(s, gs, {bx.all(), 0, n}, {bw.all(), 0, n}, {by.all(), 0, n});
    };
    engine::Stream check(dev);
    rec(check);
    check.submit_and_wait();
    std::vector<float> got(x.size());
    dev.download(by, 0, got.data(), got.size() * 4);
    // Check 64 spread entries against the double-precision dot product.
    std::vector<float> sample, want;
    for (uint32_t t = 0; t < 64; ++t) {
      const uint32_t m = (t * 337u) % M, c = (t * 911u) % n;
      double acc = 0;
      for (uint32_t k = 0; k < n; ++k) acc += double(x[size_t(m) * n + k]) * w[size_t(c) * n + k];
      sample.push_back(got[size_t(m) * n + c]);
      want.push_back(static_cast<float>(acc));
    }
    session.verify(r, sample, want, 1e-4f);
    if (r.ok) r.timing = time_work(dev, repeat, rec);
    session.emit(std::move(r));
  }
}

}  // namespace bench
