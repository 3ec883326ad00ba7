// SPDX-License-Identifier: MIT
// BlazePose full's heaviest layers (the profile of `vmp_bench --profile --filter "^blazepose full$"`):
// the depthwise convolutions, memory-bound, in GB/s against the in-run shader-copy ceiling (input,
// output and weights moved once: DepthwiseConv2d::bytes), and the 1x1 convolutions of few channels on
// large maps and the stem, in GFLOP/s. NHWC4, batch 1, bias + ReLU6 as in the model; each verified
// against its CPU reference before timing.
#include <cstdio>
#include <string>

#include "bench/entries.h"
#include "kernels/conv2d.h"
#include "kernels/depthwise.h"

namespace bench {

namespace {

auto sized(size_t floats) { return engine::texel_friendly_bytes(floats * 4); }

void depthwise_entry(Session& session, const char* name, uint32_t C, uint32_t H, uint32_t k, uint32_t stride) {
  if (!session.wants(name)) return;
  engine::Device& dev = session.device();
  kernels::DepthwiseShape s;
  s.H = s.W = H;
  s.C = C;
  s.KH = s.KW = k;
  s.stride = stride;
  // TFLite's SAME padding: at stride 2 one less before than after.
  const uint32_t total = k - 1 - (stride == 2 ? 1 : 0);
  s.pad_y = s.pad_x = total / 2;
  s.pad_bottom = s.pad_right = total - total / 2;
  const uint32_t cp = kernels::round_up4(C);
  const auto x = random_floats(size_t(s.N) * s.H * s.W * cp, 1);
  const auto w = random_floats(size_t(k) * k * cp, 2);
  const auto b = random_floats(cp, 3);
  const size_t out_n = size_t(s.N) * s.Ho() * s.Wo() * cp;
  engine::Buffer bx(dev, sized(x.size())), bw(dev, sized(w.size())), bb(dev, sized(b.size())), bo(dev, sized(out_n));
  dev.upload(bx, 0, x.data(), x.size() * 4);
  dev.upload(bw, 0, w.data(), w.size() * 4);
  dev.upload(bb, 0, b.data(), b.size() * 4);
  kernels::DepthwiseConv2d op(dev);
  const engine::Binding bias = bb.all();
  auto rec = [&](engine::Stream& st) { op.record(st, s, bx.all(), bw.all(), &bias, bo.all(), kernels::Activation::relu6); };
  Row r{name, "kernels", {}, kernels::DepthwiseConv2d::bytes(s), true};
  engine::Stream check(dev);
  rec(check);
  check.submit_and_wait();
  std::vector<float> got(out_n), want(out_n, 0.f);
  dev.download(bo, 0, got.data(), out_n * 4);
  kernels::depthwise_conv2d_ref(s, x.data(), w.data(), b.data(), want.data(), kernels::Activation::relu6);
  session.verify(r, got, want, 1e-4f);
  if (r.ok) r.timing = time_work(dev, session.repeat(), rec);
  const double flops = s.flops();
  const double ms = r.timing.best_estimate_ms();
  session.emit(std::move(r));
  if (ms > 0) std::printf("  %-48s   %.2f GFLOP/s\n", "", flops / (ms * 1e6));
}

void pointwise_entry(Session& session, const char* name, uint32_t Cin, uint32_t Cout, uint32_t H, uint32_t k,
                     uint32_t stride) {
  if (!session.wants(name)) return;
  engine::Device& dev = session.device();
  kernels::Conv2dShape s;
  s.H = s.W = H;
  s.Cin = Cin;
  s.Cout = Cout;
  s.KH = s.KW = k;
  s.stride = stride;
  s.pad = stride == 2 ? (k - 2) / 2 : k / 2;  // TFLite's SAME
  s.pad_end = static_cast<int32_t>(k - 1 - (stride == 2 ? 1 : 0) - s.pad);
  const uint32_t cp = kernels::round_up4(Cin), ldo = kernels::round_up4(Cout);
  const auto x = random_floats(size_t(s.N) * s.H * s.W * cp, 1);
  const auto w = random_floats(size_t(Cout) * Cin * k * k, 2);
  const auto b = random_floats(ldo, 3);
  const auto packed = kernels::pack_conv_weight(w.data(), s);
  const size_t out_n = size_t(s.N) * s.Ho() * s.Wo() * ldo;
  engine::Buffer bx(dev, sized(x.size())), bw(dev, sized(packed.size())), bb(dev, sized(b.size())), bo(dev, sized(out_n));
  dev.upload(bx, 0, x.data(), x.size() * 4);
  dev.upload(bw, 0, packed.data(), packed.size() * 4);
  dev.upload(bb, 0, b.data(), b.size() * 4);
  kernels::Conv2d conv(dev);
  kernels::Epilogue relu6;
  relu6.act = kernels::Activation::relu6;
  const engine::Binding bias = bb.all();
  auto rec = [&](engine::Stream& st) { conv.record(st, s, bx.all(), bw.all(), &bias, nullptr, bo.all(), relu6); };
  Row r{name, "kernels", {}, s.flops(), false};
  engine::Stream check(dev);
  rec(check);
  check.submit_and_wait();
  std::vector<float> got(out_n), want(out_n, 0.f);
  dev.download(bo, 0, got.data(), out_n * 4);
  kernels::conv2d_ref(s, x.data(), w.data(), b.data(), nullptr, want.data(), relu6);
  session.verify(r, got, want, 1e-4f);
  if (r.ok) r.timing = time_work(dev, session.repeat(), rec);
  const double bytes = 4.0 * (double(s.H) * s.W * cp + double(s.Ho()) * s.Wo() * ldo + double(k) * k * cp * ldo);
  const double ms = r.timing.best_estimate_ms();
  session.emit(std::move(r));
  if (ms > 0)
    std::printf("  %-48s   %.2f GB/s moved (input, output, weights once): %.2fx shader copy\n", "", bytes / (ms * 1e6),
                bytes / (ms * 1e6) / session.ceilings().shader_copy_gbps);
}

}  // namespace

void bench_mobile(Session& session) {
  if (session.tiny()) return;  // BlazePose's shapes only; the blazepose entries cover the tiny run
  session.section("kernels: BlazePose full's layers, NHWC4, + bias, ReLU6 (depthwise: memory-bound, ratio to the shader copy)");
  depthwise_entry(session, "depthwise 3x3 s1 24 @128x128", 24, 128, 3, 1);
  depthwise_entry(session, "depthwise 3x3 s2 64 @128x128", 64, 128, 3, 2);
  depthwise_entry(session, "depthwise 3x3 s1 144 @64x64", 144, 64, 3, 1);
  depthwise_entry(session, "depthwise 5x5 s2 144 @64x64", 144, 64, 5, 2);
  depthwise_entry(session, "depthwise 5x5 s1 528 @16x16", 528, 16, 5, 1);
  pointwise_entry(session, "blazepose stem conv3x3 s2 3->24 @256x256", 3, 24, 256, 3, 2);
  pointwise_entry(session, "pointwise conv1x1 24->16 @128x128", 24, 16, 128, 1, 1);
  pointwise_entry(session, "pointwise conv1x1 16->64 @128x128", 16, 64, 128, 1, 1);
  pointwise_entry(session, "pointwise conv1x1 24->144 @64x64", 24, 144, 64, 1, 1);
  pointwise_entry(session, "pointwise conv1x1 144->24 @64x64", 144, 24, 64, 1, 1);
  pointwise_entry(session, "pointwise conv1x1 88->528 @16x16", 88, 528, 16, 1, 1);
}

}  // namespace bench
