// SPDX-License-Identifier: MIT
#include <string>

#include "bench/entries.h"
#include "kernels/gemm.h"

namespace bench {

std::vector<Row> bench_gemm(engine::Device& dev, int repeat) {
  struct Shape {
    uint32_t M, N, K;
  };
  // Transformer shapes (1024 tokens = 16 clips x 64 frames, width 256, ff 1024) and the square case.
  const Shape shapes[] = {{1024, 256, 256}, {1024, 768, 256}, {1024, 1024, 256}, {1024, 256, 1024}, {1024, 1024, 1024}};
  std::vector<Row> rows;
  kernels::Gemm gemm(dev);
  const std::string variant = gemm.variant() == kernels::Gemm::Variant::subgroup
                                  ? "sg" + std::to_string(gemm.subgroup_size())
                                  : std::string("simple");
  for (const Shape& sh : shapes) {
    auto x = random_floats(size_t(sh.M) * sh.K, 3), w = random_floats(size_t(sh.N) * sh.K, 4),
         b = random_floats(sh.N, 5);
    engine::Buffer bx(dev, x.size() * 4, engine::MemoryKind::device, "x");
    engine::Buffer bw(dev, w.size() * 4, engine::MemoryKind::device, "w");
    engine::Buffer bb(dev, b.size() * 4, engine::MemoryKind::device, "b");
    engine::Buffer by(dev, size_t(sh.M) * sh.N * 4, engine::MemoryKind::device, "y");
    dev.upload(bx, 0, x.data(), x.size() * 4);
    dev.upload(bw, 0, w.data(), w.size() * 4);
    dev.upload(bb, 0, b.data(), b.size() * 4);
    engine::Binding bias = bb.all();
    kernels::LinearArgs args{sh.M, sh.N, sh.K, bx.all(), bw.all(), by.all()};
    args.bias = &bias;
    auto rec = [&](engine::Stream& s) { kernels::record_linear(gemm, s, args); };

    kernels::GemmShape gs;
    gs.M = sh.M;
    gs.N = sh.N;
    gs.K = sh.K;
    Row r{"linear " + variant + " M=" + std::to_string(sh.M) + " N=" + std::to_string(sh.N) + " K=" +
              std::to_string(sh.K),
          {}, kernels::Gemm::flops(gs), false};
    engine::Stream check(dev);
    rec(check);
    check.submit_and_wait();
    std::vector<float> got(size_t(sh.M) * sh.N), want(got.size());
    dev.download(by, 0, got.data(), got.size() * 4);
    const uint32_t zero[3] = {0, 0, 0};
    kernels::gemm_ref(gs, {x.data(), 0, sh.K, {0, 0, 0}}, {w.data(), 0, sh.K, {0, 0, 0}}, want.data(), 0, sh.N, zero,
                      b.data(), nullptr, {});
    r.ok = matches(got, want, 1e-4f, r.note);
    if (r.ok) r.timing = time_work(dev, repeat, rec);
    rows.push_back(r);
  }
  return rows;
}

}  // namespace bench
