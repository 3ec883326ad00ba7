// SPDX-License-Identifier: MIT
// Convolutions at HRNet-W32 shapes (docs/MODEL.md §6), NHWC4, batch 1.
#include <cstdio>
#include <string>

#include "bench/entries.h"
#include "kernels/conv2d.h"
#include "kernels/winograd.h"

namespace bench {

void bench_conv(Session& session) {
  engine::Device& dev = session.device();
  struct Case {
    const char* name;
    uint32_t C_in, C_out, H, k, stride;
  };
  const Case base[] = {{"conv3x3 256->256 @56x56", 256, 256, 56, 3, 1}, {"conv3x3 32->32 @56x56", 32, 32, 56, 3, 1},
                       {"conv3x3 64->64 @28x28", 64, 64, 28, 3, 1},     {"conv3x3 128->128 @14x14", 128, 128, 14, 3, 1},
                       {"conv3x3 256->256 @7x7", 256, 256, 7, 3, 1},
                       {"conv3x3 256->256 @14x14", 256, 256, 14, 3, 1},    {"conv1x1 256->64 @56x56", 256, 64, 56, 1, 1},
                       {"stem conv3x3 s2 3->64 @224x224", 3, 64, 224, 3, 2}};
  const Case tiny[] = {{"conv3x3 64->64 @14x14", 64, 64, 14, 3, 1}, {"conv1x1 64->32 @14x14", 64, 32, 14, 1, 1},
                       {"stem conv3x3 s2 3->64 @32x32", 3, 64, 32, 3, 2}};
  kernels::Conv2d conv(dev);
  kernels::WinogradConv3x3 winograd(dev);
  session.section(std::string("kernels: conv2d NHWC4, ") +
                  (conv.variant() == kernels::Conv2d::Variant::subgroup ? "subgroup" : "simple") +
                  " variant, with bias + ReLU (compute-bound; ratio to the arithmetic ceiling)");
  auto run = [&](const Case& c) {
    if (!session.wants(c.name)) return;
    kernels::Conv2dShape s;
    s.H = s.W = c.H;
    s.Cin = c.C_in;
    s.Cout = c.C_out;
    s.KH = s.KW = c.k;
    s.stride = c.stride;
    s.pad = c.k / 2;
    const uint32_t cp = kernels::round_up4(s.Cin), ldo = kernels::round_up4(s.Cout);
    auto x = random_floats(size_t(s.N) * s.H * s.W * cp, 1);
    auto w = random_floats(size_t(s.Cout) * s.Cin * s.KH * s.KW, 2);
    auto b = random_floats(ldo, 3);
    const auto packed = kernels::pack_conv_weight(w.data(), s);
    const size_t out_n = size_t(s.N) * s.Ho() * s.Wo() * ldo;
    // Texel-friendly sizes, as the executor gives its tensors: llvmpipe picks a slower shader variant
    // for views of some sizes (engine/buffer.h), which would time the driver's switch, not the kernel.
    auto sized = [](size_t floats) { return engine::texel_friendly_bytes(floats * 4); };
    engine::Buffer bx(dev, sized(x.size())), bw(dev, sized(packed.size())), bb(dev, sized(b.size())), bo(dev, sized(out_n));
    dev.upload(bx, 0, x.data(), x.size() * 4);
    dev.upload(bw, 0, packed.data(), packed.size() * 4);
    dev.upload(bb, 0, b.data(), b.size() * 4);
    kernels::Epilogue relu;
    relu.act = kernels::Activation::relu;
    const engine::Binding bias = bb.all();
    auto rec = [&](engine::Stream& st) { conv.record(st, s, bx.all(), bw.all(), &bias, nullptr, bo.all(), relu); };
    Row r{c.name, "kernels", {}, s.flops(), false};
    engine::Stream check(dev);
    rec(check);
    check.submit_and_wait();
    std::vector<float> got(out_n), want(out_n, 0.f);
    dev.download(bo, 0, got.data(), out_n * 4);
    kernels::conv2d_ref(s, x.data(), w.data(), b.data(), nullptr, want.data(), relu);
    for (size_t i = 0; i < out_n; ++i)
      if (i % ldo >= s.Cout) got[i] = want[i] = 0.f;  // channel padding is not the kernel's output
    session.verify(r, got, want, 1e-4f);
    if (r.ok) r.timing = time_work(dev, session.repeat(), rec);
    const bool quoted_peer = r.ok && std::string(c.name) == "conv3x3 256->256 @56x56";
    const double rate = r.rate();
    session.emit(std::move(r));
    if (quoted_peer)  // not measured here: ncnn is not a Debian package
      std::printf("  %-48s   ncnn Vulkan on lavapipe, quoted (docs/LAVAPIPE.md 8): about 34 GFLOP/s -> vmp %.2fx\n", "",
                  rate / 34.0);
    if (!kernels::winograd_applies(s)) return;
    // The same convolution by Winograd F(2x2, 3x3), its rate in the direct convolution's FLOPs (what
    // it replaces), so that it compares with the row above and with the arithmetic ceiling as it is.
    const auto u = kernels::pack_winograd_weight(w.data(), s);
    engine::Buffer bu(dev, sized(u.size())), scratch(dev, kernels::WinogradConv3x3::scratch_bytes(s));
    dev.upload(bu, 0, u.data(), u.size() * 4);
    auto rec_w = [&](engine::Stream& st) {
      winograd.record(st, s, bx.all(), bu.all(), &bias, nullptr, bo.all(), scratch.all(), relu);
    };
    Row rw{std::string(c.name) + " winograd", "kernels", {}, s.flops(), false};
    engine::Stream check_w(dev);
    rec_w(check_w);
    check_w.submit_and_wait();
    dev.download(bo, 0, got.data(), out_n * 4);
    for (size_t i = 0; i < out_n; ++i)
      if (i % ldo >= s.Cout) got[i] = 0.f;
    session.verify(rw, got, want, 1e-4f);
    if (rw.ok) rw.timing = time_work(dev, session.repeat(), rec_w);
    session.emit(std::move(rw));
  };
  if (session.tiny())
    for (const Case& c : tiny) run(c);
  else
    for (const Case& c : base) run(c);
}

}  // namespace bench
