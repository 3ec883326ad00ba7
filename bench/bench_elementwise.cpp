// SPDX-License-Identifier: MIT
#include "bench/entries.h"
#include "kernels/copy.h"
#include "kernels/scaled_add.h"

namespace bench {

std::vector<Row> bench_elementwise(engine::Device& dev, int repeat) {
  std::vector<Row> rows;
  const uint32_t n = 1u << 24;  // 64 MiB per tensor
  const size_t bytes = size_t(n) * 4;
  auto x = random_floats(n, 1), y = random_floats(n, 2);
  engine::Buffer bx(dev, bytes, engine::MemoryKind::device, "x"), by(dev, bytes, engine::MemoryKind::device, "y"),
      bo(dev, bytes, engine::MemoryKind::device, "out");
  dev.upload(bx, 0, x.data(), bytes);
  dev.upload(by, 0, y.data(), bytes);
  std::vector<float> want(n), got(n);
  auto verify_and_time = [&](Row r, auto&& rec, const std::vector<float>& expected) {
    engine::Stream check(dev);
    rec(check);
    check.submit_and_wait();
    dev.download(bo, 0, got.data(), bytes);
    r.ok = matches(got, expected, 1e-6f, r.note);
    if (r.ok) r.timing = time_work(dev, repeat, rec);
    rows.push_back(r);
  };

  kernels::ScaledAdd add(dev);
  kernels::scaled_add_ref(x.data(), y.data(), want.data(), n, 0.5f, -2.f);
  verify_and_time(Row{"scaled_add n=16M", {}, kernels::ScaledAdd::bytes(n), true},
                  [&](engine::Stream& s) { add.record(s, bx.all(), by.all(), bo.all(), n, 0.5f, -2.f); }, want);
  kernels::Copy copy(dev);
  verify_and_time(Row{"copy (shader) n=16M", {}, kernels::Copy::bytes(n), true},
                  [&](engine::Stream& s) { copy.record(s, bx.all(), bo.all(), n); }, x);
  return rows;
}

}  // namespace bench
