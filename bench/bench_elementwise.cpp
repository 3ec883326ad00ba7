// SPDX-License-Identifier: MIT
#include "bench/entries.h"
#include "kernels/copy.h"
#include "kernels/scaled_add.h"

namespace bench {

void bench_elementwise(Session& s) {
  engine::Device& dev = s.device();
  const uint32_t n = s.tiny() ? (1u << 20) : (1u << 24);
  const std::string size = s.tiny() ? "1M" : "16M";
  const std::string add_name = "scaled_add n=" + size, copy_name = "copy (shader) n=" + size;
  if (!s.wants(add_name) && !s.wants(copy_name)) return;
  s.section("kernels: elementwise (memory-bound; ratio to the shader-copy ceiling)");
  const size_t bytes = size_t(n) * 4;
  auto x = random_floats(n, 1), y = random_floats(n, 2);
  engine::Buffer bx(dev, bytes, engine::MemoryKind::device, "x"), by(dev, bytes, engine::MemoryKind::device, "y"),
      bo(dev, bytes, engine::MemoryKind::device, "out");
  dev.upload(bx, 0, x.data(), bytes);
  dev.upload(by, 0, y.data(), bytes);
  auto run = [&](Row r, auto&& rec, const std::vector<float>& expected) {
    if (!s.wants(r.name)) return;
    engine::Stream check(dev);
    rec(check);
    check.submit_and_wait();
    std::vector<float> got(n);
    dev.download(bo, 0, got.data(), bytes);
    s.verify(r, std::move(got), expected, 1e-6f);
    if (r.ok) r.timing = time_work(dev, s.repeat(), rec);
    s.emit(std::move(r));
  };

  kernels::ScaledAdd add(dev);
  std::vector<float> want(n);
  kernels::scaled_add_ref(x.data(), y.data(), want.data(), n, 0.5f, -2.f);
  run(Row{add_name, "kernels", {}, kernels::ScaledAdd::bytes(n), true},
      [&](engine::Stream& st) { add.record(st, bx.all(), by.all(), bo.all(), n, 0.5f, -2.f); }, want);
  kernels::Copy copy(dev);
  run(Row{copy_name, "kernels", {}, kernels::Copy::bytes(n), true},
      [&](engine::Stream& st) { copy.record(st, bx.all(), bo.all(), n); }, x);
}

}  // namespace bench
