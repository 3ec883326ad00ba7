// SPDX-License-Identifier: MIT
// Attention and a whole post-norm TransformerEncoderLayer (d 256, 4 heads, ff 1024, GELU; PyTorch's
// layer math, docs/MODEL.md §3) through vmp's kernels, checked against the CPU references.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "bench/entries.h"
#include "engine/executor.h"
#include "kernels/attention.h"
#include "kernels/gemm.h"
#include "kernels/layernorm.h"
#include "kernels/ops.h"
#include "vmp/model/transformer.h"

namespace bench {
namespace {

struct Dev {
  engine::Device& d;
  engine::Buffer make(const std::vector<float>& v, const char* label) {
    engine::Buffer b(d, v.size() * 4, engine::MemoryKind::device, label);
    d.upload(b, 0, v.data(), v.size() * 4);
    return b;
  }
  engine::Buffer zeros(size_t n, const char* label) { return engine::Buffer(d, n * 4, engine::MemoryKind::device, label); }
  std::vector<float> read(const engine::Buffer& b, size_t n) {
    std::vector<float> v(n);
    d.download(b, 0, v.data(), n * 4);
    return v;
  }
};

// softmax(Q K^T / sqrt(dh)) V on packed qkv [B, T, 3C] (self-attention, as the models run it), checked
// against the CPU reference before it is timed.
struct AttentionBench {
  Dev& h;
  std::vector<float> qkv;
  engine::Buffer qkv_b, att_b, scores;
  kernels::AttentionArgs args;
  std::vector<float> want;

  AttentionBench(Dev& dev, uint32_t B, uint32_t T, uint32_t C, uint32_t H)
      : h(dev), qkv(random_floats(size_t(B) * T * 3 * C, 11)), qkv_b(h.make(qkv, "qkv")),
        att_b(h.zeros(size_t(B) * T * C, "att")) {
    args.batch = B;
    args.heads = H;
    args.q_len = args.kv_len = T;
    args.head_dim = C / H;
    args.q = {qkv_b.all(), 0, 3 * C};
    args.k = {qkv_b.all(), C, 3 * C};
    args.v = {qkv_b.all(), 2 * C, 3 * C};
    args.out = {att_b.all(), 0, C};
    scores = h.zeros(kernels::Attention::scores_floats(args), "scores");
    args.scores = scores.all();
  }

  void entry(Session& session, const std::string& name, const kernels::Attention& launcher) {
    if (!session.wants(name)) return;
    const uint32_t B = args.batch, T = args.q_len, C = args.heads * args.head_dim;
    if (want.empty()) {
      want.resize(size_t(B) * T * C);
      kernels::attention_ref(B, args.heads, T, T, args.head_dim, {qkv.data(), 0, 3 * C, 0}, {qkv.data(), C, 3 * C, 0},
                             {qkv.data(), 2 * C, 3 * C, 0}, want.data(), 0, C, 0, nullptr, 0, 0.f);
    }
    Row r{name, "kernels", {}, kernels::Attention::flops(args), false};
    auto rec = [&](engine::Stream& s) { launcher.record(s, args); };
    engine::Stream check(h.d);
    rec(check);
    check.submit_and_wait();
    session.verify(r, h.read(att_b, want.size()), want, 1e-4f);
    if (r.ok) r.timing = time_work(h.d, session.repeat(), rec);
    session.emit(std::move(r));
  }
};

}  // namespace

void bench_transformer(Session& session) {
  engine::Device& dev = session.device();
  const int repeat = session.repeat();
  const std::string attn_name = session.tiny() ? "attention B=2 H=4 L=64 dh=64" : "attention B=16 H=4 L=64 dh=64";
  // The generator's self-attention (d 128, 4 heads, 32 frames) as rectify's fit decodes it: a window's 32
  // latent directions a batch of 32 clips, 8 windows at a time.
  const uint32_t gen_clips = session.tiny() ? 8 : 256;
  const std::string gen_name = "generator attention B=" + std::to_string(gen_clips) + " H=4 L=32 dh=32";
  const std::string layer_name =
      session.tiny() ? "TransformerEncoderLayer 2x64x256 ff1024" : "TransformerEncoderLayer 16x64x256 ff1024";
  const std::string unfused_name = attn_name + ", three dispatches", gen_unfused_name = gen_name + ", three dispatches";
  if (!session.wants(attn_name) && !session.wants(unfused_name) && !session.wants(gen_name) &&
      !session.wants(gen_unfused_name) && !session.wants(layer_name))
    return;
  session.section("kernels: attention and a transformer layer (ratio to the arithmetic ceiling)");
  Dev h{dev};
  kernels::Gemm gemm(dev);
  kernels::Attention attention(dev, gemm);
  kernels::LayerNorm layernorm(dev);
  const uint32_t B = session.tiny() ? 2 : 16, T = 64, C = 256, H = 4, F = 1024, N = B * T;

  // --- attention alone: the fused one-pass kernel (the default), and the three-dispatch path it replaces
  // beside it
  kernels::Attention unfused(dev, gemm, kernels::Attention::Path::unfused);
  AttentionBench wide(h, B, T, C, H);
  wide.entry(session, attn_name, attention);
  wide.entry(session, unfused_name, unfused);
  if (session.wants(gen_name) || session.wants(gen_unfused_name)) {
    AttentionBench generator(h, gen_clips, 32, 128, 4);
    generator.entry(session, gen_name, attention);
    generator.entry(session, gen_unfused_name, unfused);
  }
  if (!session.wants(layer_name)) return;
  const kernels::AttentionArgs& args = wide.args;
  const engine::Buffer &qkv_b = wide.qkv_b, &att_b = wide.att_b;

  // --- the encoder layer
  const float s_in = 1.f / std::sqrt(float(C)), s_ff = 1.f / std::sqrt(float(F));
  auto x = random_floats(size_t(N) * C, 20);
  auto w_in = random_floats(size_t(3 * C) * C, 21), b_in = random_floats(3 * C, 22);
  auto w_out = random_floats(size_t(C) * C, 23), b_out = random_floats(C, 24);
  auto w1 = random_floats(size_t(F) * C, 25), b1 = random_floats(F, 26);
  auto w2 = random_floats(size_t(C) * F, 27), b2 = random_floats(C, 28);
  for (auto* w : {&w_in, &w_out, &w1}) for (float& v : *w) v *= s_in;  // keep activations O(1)
  for (float& v : w2) v *= s_ff;
  std::vector<float> ln(4 * C);  // gamma1, beta1, gamma2, beta2
  for (uint32_t c = 0; c < C; ++c) {
    ln[c] = 1.f + 0.1f * std::sin(float(c));
    ln[C + c] = 0.05f * std::cos(float(c));
    ln[2 * C + c] = 1.f - 0.1f * std::cos(float(c));
    ln[3 * C + c] = 0.02f * std::sin(0.5f * float(c));
  }
  kernels::Linear in_proj(dev, gemm, C, 3 * C, w_in.data(), b_in.data());
  kernels::Linear out_proj(dev, gemm, C, C, w_out.data(), b_out.data());
  kernels::Linear ff1(dev, gemm, C, F, w1.data(), b1.data());
  kernels::Linear ff2(dev, gemm, F, C, w2.data(), b2.data());
  engine::Buffer x_b = h.make(x, "x"), ln_b = h.make(ln, "ln"), y_b = h.zeros(size_t(N) * C, "y"),
                 x1_b = h.zeros(size_t(N) * C, "x1"), ff_b = h.zeros(size_t(N) * F, "ff"),
                 out_b = h.zeros(size_t(N) * C, "out");
  const engine::Binding ln_bind = ln_b.all(), x_bind = x_b.all(), x1_bind = x1_b.all();
  kernels::Epilogue gelu;
  gelu.act = kernels::Activation::gelu;
  auto norm = [&](const engine::Buffer& in, const engine::Buffer& out, uint32_t gamma_off) {
    kernels::LayerNormArgs a;
    a.rows = N;
    a.C = C;
    a.x = in.all();
    a.out = out.all();
    a.gamma = a.beta = &ln_bind;
    a.gamma_off = gamma_off;
    a.beta_off = gamma_off + C;
    return a;
  };
  auto rec = [&](engine::Stream& s) {
    in_proj.record(s, N, x_b.all(), qkv_b.all());
    s.barrier();
    attention.record(s, args);
    s.barrier();
    out_proj.record(s, N, att_b.all(), y_b.all(), {}, &x_bind);  // x + SA(x)
    s.barrier();
    layernorm.record(s, norm(y_b, x1_b, 0));
    s.barrier();
    ff1.record(s, N, x1_b.all(), ff_b.all(), gelu);
    s.barrier();
    ff2.record(s, N, ff_b.all(), y_b.all(), {}, &x1_bind);  // x1 + FF(x1)
    s.barrier();
    layernorm.record(s, norm(y_b, out_b, 2 * C));
  };
  Row r{layer_name, "kernels", {}, 0, false};
  r.work = 2.0 * N * (double(C) * 3 * C + double(C) * C + 2.0 * C * F) + kernels::Attention::flops(args);
  {
    engine::Stream check(dev);
    rec(check);
    check.submit_and_wait();
    // The same layer from the CPU references.
    const uint32_t zero[3] = {0, 0, 0};
    auto linear_ref = [&](const std::vector<float>& in, uint32_t K, const std::vector<float>& w,
                          const std::vector<float>& b, uint32_t M2, const float* residual, const kernels::Epilogue& ep) {
      std::vector<float> out(size_t(N) * M2);
      kernels::GemmShape g;
      g.M = N;
      g.N = M2;
      g.K = K;
      kernels::gemm_ref(g, {in.data(), 0, K, {0, 0, 0}}, {w.data(), 0, K, {0, 0, 0}}, out.data(), 0, M2, zero, b.data(),
                        residual, ep);
      return out;
    };
    auto qkv_ref = linear_ref(x, C, w_in, b_in, 3 * C, nullptr, {});
    std::vector<float> att(size_t(N) * C);
    kernels::attention_ref(B, H, T, T, C / H, {qkv_ref.data(), 0, 3 * C, 0}, {qkv_ref.data(), C, 3 * C, 0},
                           {qkv_ref.data(), 2 * C, 3 * C, 0}, att.data(), 0, C, 0, nullptr, 0, 0.f);
    auto y = linear_ref(att, C, w_out, b_out, C, x.data(), {});
    std::vector<float> x1(size_t(N) * C), out(size_t(N) * C);
    kernels::layernorm_ref(norm(y_b, x1_b, 0), y.data(), nullptr, ln.data(), ln.data(), x1.data());
    auto f = linear_ref(x1, C, w1, b1, F, nullptr, gelu);
    auto y2 = linear_ref(f, F, w2, b2, C, x1.data(), {});
    kernels::layernorm_ref(norm(y_b, out_b, 2 * C), y2.data(), nullptr, ln.data(), ln.data(), out.data());
    session.verify(r, h.read(out_b, out.size()), out, 2e-4f);
  }
  if (r.ok) r.timing = time_work(dev, repeat, rec);
  const std::vector<float> direct = h.read(out_b, size_t(N) * C);
  const double layer_flops = r.work;
  session.emit(std::move(r));

  // The same layer built as a graph and run by the executor (planned arena, tracked barriers).
  const std::string graph_name = layer_name + " (graph)";
  if (!session.wants(graph_name)) return;
  engine::Graph g;
  vmp::EncoderLayerConfig cfg;
  cfg.batch = B;
  cfg.tokens = T;
  engine::TensorId gx = g.input("x", {B, T, C});
  engine::TensorId gy = vmp::add_encoder_layer(g, gx, "layer", cfg);
  g.mark_output(gy);
  std::vector<float> g1(ln.begin(), ln.begin() + C), be1(ln.begin() + C, ln.begin() + 2 * C),
      g2(ln.begin() + 2 * C, ln.begin() + 3 * C), be2(ln.begin() + 3 * C, ln.end());
  const std::map<std::string, const std::vector<float>*> weights = {
      {"layer.self_attn.in_proj_weight", &w_in}, {"layer.self_attn.in_proj_bias", &b_in},
      {"layer.self_attn.out_proj.weight", &w_out}, {"layer.self_attn.out_proj.bias", &b_out},
      {"layer.linear1.weight", &w1}, {"layer.linear1.bias", &b1}, {"layer.linear2.weight", &w2},
      {"layer.linear2.bias", &b2}, {"layer.norm1.weight", &g1}, {"layer.norm1.bias", &be1},
      {"layer.norm2.weight", &g2}, {"layer.norm2.bias", &be2}};
  const engine::OpRegistry& ops = kernels::all_ops();
  engine::ExecutorOptions eo;
  eo.profile = session.profile();
  engine::Executor ex(dev, g, ops, [&](const engine::TensorDesc& d) { return *weights.at(d.name); }, eo);
  ex.set_input("x", x);
  Row gr{graph_name, "kernels", {}, layer_flops, false};
  ex.run();
  session.verify(gr, ex.output(g.desc(gy).name), direct, 1e-5f);
  if (gr.ok) gr.timing.wall_ms = time_calls(repeat, [&] { ex.run(); });
  session.emit(std::move(gr));
  std::printf("  %-48s   activations: peak %.2f MiB planned vs %.2f MiB unplanned; %u barriers for %zu nodes\n", "",
              ex.plan().peak / 1048576.0, ex.plan().total / 1048576.0, ex.barriers(), g.nodes().size());
  if (session.profile()) std::printf("%s", ex.profile_table().c_str());
}

}  // namespace bench
