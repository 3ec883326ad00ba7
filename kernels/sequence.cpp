// SPDX-License-Identifier: MIT
#include "kernels/sequence.h"

#include <cmath>

#include "kernels/launch.h"
#include "kernels/op_adapter.h"
#include "vmp_shaders.h"

namespace kernels {

using engine::BindingKind;
constexpr BindingKind kTex = BindingKind::texel_rgba32f;

std::vector<float> positional_encoding_table(uint32_t length, uint32_t C) {
  std::vector<float> pe(size_t(length) * C);
  for (uint32_t p = 0; p < length; ++p)
    for (uint32_t i = 0; 2 * i < C; ++i) {
      const double angle = p * std::exp(-double(2 * i) * std::log(10000.0) / C);
      pe[size_t(p) * C + 2 * i] = static_cast<float>(std::sin(angle));
      if (2 * i + 1 < C) pe[size_t(p) * C + 2 * i + 1] = static_cast<float>(std::cos(angle));
    }
  return pe;
}

AddBroadcast::AddBroadcast(engine::Device& d)
    : device_(d), pipeline_(elementwise_pipeline(d, shaders::add_broadcast, {kTex, kTex, BindingKind::storage},
                                                 sizeof(AddBroadcastPush))) {}

void AddBroadcast::record(engine::Stream& s, const engine::Binding& x, const engine::Binding& y,
                          const engine::Binding& out, uint32_t n, uint32_t period, uint32_t y_off) const {
  require_quads("add_broadcast", {n, period, y_off});
  if (n == 0 || period == 0) VMP_FAIL("add_broadcast: n and period must be positive");
  require_floats("add_broadcast", "x", x, n);
  require_floats("add_broadcast", "out", out, n);
  require_floats("add_broadcast", "y", y, uint64_t(y_off) + period);
  s.dispatch(pipeline_, {x, y, out}, AddBroadcastPush{n / 4, period / 4, y_off / 4},
             engine::grid_1d(device_, n / 4, kLocalSize));
}

Reparameterize::Reparameterize(engine::Device& d)
    : device_(d), pipeline_(elementwise_pipeline(d, shaders::reparameterize, {kTex, kTex, kTex, BindingKind::storage},
                                                 sizeof(ReparameterizePush))) {}

void Reparameterize::record(engine::Stream& s, const engine::Binding& mu, const engine::Binding& logvar,
                            const engine::Binding& eps, const engine::Binding& z, const ReparameterizePush& p) const {
  require_quads("reparameterize", {p.C, p.mu_off, p.mu_ld, p.lv_off, p.lv_ld});
  if (p.B == 0 || p.C == 0) VMP_FAIL("reparameterize: empty shape");
  require_floats("reparameterize", "mu", mu, p.mu_off + uint64_t(p.B - 1) * p.mu_ld + p.C);
  require_floats("reparameterize", "logvar", logvar, p.lv_off + uint64_t(p.B - 1) * p.lv_ld + p.C);
  require_floats("reparameterize", "eps", eps, uint64_t(p.B) * p.C);
  require_floats("reparameterize", "z", z, uint64_t(p.B) * p.C);
  s.dispatch(pipeline_, {mu, logvar, eps, z}, p, engine::grid_1d(device_, uint64_t(p.B) * p.C / 4, kLocalSize));
}

MaskedMean::MaskedMean(engine::Device& d)
    : device_(d), pipeline_(elementwise_pipeline(d, shaders::masked_mean,
                                                 {kTex, BindingKind::texel_r32f, BindingKind::storage},
                                                 sizeof(MaskedMeanPush))) {}

void MaskedMean::record(engine::Stream& s, const engine::Binding& x, const engine::Binding& mask,
                        const engine::Binding& out, const MaskedMeanPush& p) const {
  require_quads("masked_mean", {p.C, p.sb, p.st});
  if (p.B == 0 || p.T == 0 || p.C == 0) VMP_FAIL("masked_mean: empty shape");
  require_floats("masked_mean", "x", x, uint64_t(p.B - 1) * p.sb + uint64_t(p.T - 1) * p.st + p.C);
  require_floats("masked_mean", "mask", mask, uint64_t(p.B) * p.T);
  require_floats("masked_mean", "out", out, uint64_t(p.B) * p.C);
  s.dispatch(pipeline_, {x, mask, out}, p, engine::grid_1d(device_, uint64_t(p.B) * p.C / 4, kLocalSize));
}

CopyRows::CopyRows(engine::Device& d)
    : device_(d),
      pipeline_(elementwise_pipeline(d, shaders::copy_rows, {kTex, BindingKind::storage}, sizeof(CopyRowsPush))) {}

void CopyRows::record(engine::Stream& s, const engine::Binding& src, const engine::Binding& dst,
                      const CopyRowsPush& p) const {
  require_quads("copy_rows", {p.C, p.src_off, p.ssb, p.sst, p.dst_off, p.dsb, p.dst});
  if (p.B == 0 || p.T == 0 || p.C == 0) VMP_FAIL("copy_rows: empty shape");
  require_floats("copy_rows", "src", src, p.src_off + uint64_t(p.B - 1) * p.ssb + uint64_t(p.T - 1) * p.sst + p.C);
  require_floats("copy_rows", "dst", dst, p.dst_off + uint64_t(p.B - 1) * p.dsb + uint64_t(p.T - 1) * p.dst + p.C);
  s.dispatch(pipeline_, {src, dst}, p, engine::grid_1d(device_, uint64_t(p.B) * p.T * p.C / 4, kLocalSize));
}

GateMix::GateMix(engine::Device& d)
    : device_(d),
      pipeline_(elementwise_pipeline(d, shaders::gate_mix, {kTex, kTex, kTex, BindingKind::storage}, sizeof(GateMixPush))) {}

void GateMix::record(engine::Stream& s, const engine::Binding& xs, const engine::Binding& xt, const engine::Binding& g,
                     const engine::Binding& out, uint32_t frames, uint32_t tokens, uint32_t C, uint32_t ldg) const {
  require_quads("gate_mix", {C, ldg});
  if (!frames || !tokens || !C || ldg < 2 * C) VMP_FAIL("gate_mix: empty shape or gate rows shorter than 2C");
  const uint64_t n = uint64_t(frames) * tokens * C;
  require_floats("gate_mix", "xs", xs, n);
  require_floats("gate_mix", "xt", xt, n);
  require_floats("gate_mix", "out", out, n);
  require_floats("gate_mix", "gate", g, uint64_t(frames - 1) * ldg + 2 * C);
  s.dispatch(pipeline_, {xs, xt, g, out}, GateMixPush{frames, tokens, C / 4, ldg / 4}, engine::grid_1d(device_, n / 4, kLocalSize));
}

// The graph ops on these launchers: engine::OpKernel adapters, each with what it computes, and
// their registration, which kernels::register_ops() calls.

namespace {

using namespace adapter;

// prepend (prefix [C] or [P, C], x [B, T, C]) -> [B, P + T, C]: learned tokens before every sequence
// (ACTOR's mu and sigma queries).
class PrependOp : public engine::OpKernel {
 public:
  PrependOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    expect_arity(n, 2, 2, 1);
    const TensorDesc &p = in_desc(g, n, 0), &x = in_desc(g, n, 1), &y = out_desc(g, n, 0);
    if ((p.shape.size() != 1 && p.shape.size() != 2) || x.shape.size() != 3 || p.last() != x.shape[2])
      VMP_FAIL("prefix must be [C] or [P, C] and x [B, T, C] with the same C");
    B_ = x.shape[0];
    P_ = p.shape.size() == 2 ? p.shape[0] : 1;
    T_ = x.shape[1];
    ld_ = x.row_stride();
    if (y.shape != std::vector<uint32_t>{B_, P_ + T_, x.shape[2]}) VMP_FAIL("output must be [B, P + T, C]");
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    const uint32_t L = P_ + T_;
    op_.record(s, in[0].binding, out[0].binding, CopyRowsPush{B_, P_, ld_, 0, 0, ld_, 0, L * ld_, ld_});
    op_.record(s, in[1].binding, out[0].binding, CopyRowsPush{B_, T_, ld_, 0, T_ * ld_, ld_, P_ * ld_, L * ld_, ld_});
  }

 private:
  CopyRows op_;
  uint32_t B_, P_, T_, ld_;
};

// rows (x [B, T, C]) -> [B, count, C]: tokens start .. start+count-1 of every sequence; attr start.
class RowsOp : public engine::OpKernel {
 public:
  RowsOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    expect_arity(n, 1, 1, 1);
    const TensorDesc &x = in_desc(g, n, 0), &y = out_desc(g, n, 0);
    start_ = static_cast<uint32_t>(n.attrs.number("start", 0));
    if (x.shape.size() != 3 || y.shape.size() != 3 || y.shape[0] != x.shape[0] || y.shape[2] != x.shape[2] ||
        start_ + y.shape[1] > x.shape[1])
      VMP_FAIL("output must be [B, count, C] with start + count within x's tokens");
    B_ = x.shape[0];
    T_ = x.shape[1];
    count_ = y.shape[1];
    ld_ = x.row_stride();
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    op_.record(s, in[0].binding, out[0].binding,
               CopyRowsPush{B_, count_, ld_, start_ * ld_, T_ * ld_, ld_, 0, count_ * ld_, ld_});
  }

 private:
  CopyRows op_;
  uint32_t B_, T_, count_, start_, ld_;
};

// add_positional (x [B, T, C]) -> x + pe[offset .. offset + T), ACTOR's sinusoidal table; attr offset.
class AddPositionalOp : public engine::OpKernel {
 public:
  AddPositionalOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    expect_arity(n, 1, 1, 1);
    const TensorDesc& x = in_desc(g, n, 0);
    expect_same(x, out_desc(g, n, 0));
    if (x.shape.size() != 3 || x.last() % 4) VMP_FAIL("x must be [B, T, C] with C a multiple of 4");
    const uint32_t offset = static_cast<uint32_t>(n.attrs.number("offset", 0));
    n_ = static_cast<uint32_t>(x.elements());
    period_ = x.shape[1] * x.shape[2];
    const auto pe = positional_encoding_table(offset + x.shape[1], x.shape[2]);
    table_ = std::make_unique<engine::Buffer>(d, size_t(period_) * 4, engine::MemoryKind::device, "positional table");
    d.upload(*table_, 0, pe.data() + size_t(offset) * x.shape[2], size_t(period_) * 4);
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    op_.record(s, in[0].binding, table_->all(), out[0].binding, n_, period_, 0);
  }
  int in_place_input() const override { return 0; }

 private:
  AddBroadcast op_;
  uint32_t n_, period_;
  std::unique_ptr<engine::Buffer> table_;
};

// positional_queries () -> [B, T, C]: pe[t] for every sample (the generator's time queries,
// zeros + positions).
class PositionalQueriesOp : public engine::OpKernel {
 public:
  PositionalQueriesOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    expect_arity(n, 0, 0, 1);
    const TensorDesc& y = out_desc(g, n, 0);
    if (y.shape.size() != 3 || y.last() % 4) VMP_FAIL("output must be [B, T, C] with C a multiple of 4");
    B_ = y.shape[0];
    T_ = y.shape[1];
    C_ = y.shape[2];
    const auto pe = positional_encoding_table(T_, C_);
    table_ = std::make_unique<engine::Buffer>(d, pe.size() * 4, engine::MemoryKind::device, "time queries");
    d.upload(*table_, 0, pe.data(), pe.size() * 4);
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>&, const std::vector<BoundTensor>& out) const override {
    op_.record(s, table_->all(), out[0].binding, CopyRowsPush{B_, T_, C_, 0, 0, C_, 0, T_ * C_, C_});
  }

 private:
  CopyRows op_;
  uint32_t B_, T_, C_;
  std::unique_ptr<engine::Buffer> table_;
};

// token_mean (x [B, L, C]) -> [B, C]: the mean over the tokens.
class TokenMeanOp : public engine::OpKernel {
 public:
  TokenMeanOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    expect_arity(n, 1, 1, 1);
    const TensorDesc &x = in_desc(g, n, 0), &y = out_desc(g, n, 0);
    if (x.shape.size() != 3 || x.last() % 4 || y.rows() != x.shape[0] || y.last() != x.last())
      VMP_FAIL("x must be [B, L, C] (C a multiple of 4) and the output [B, C]");
    p_ = MaskedMeanPush{x.shape[0], x.shape[1], x.last(), x.shape[1] * x.last(), x.last()};
    const std::vector<float> ones(size_t(p_.B) * p_.T, 1.f);
    ones_ = std::make_unique<engine::Buffer>(d, ones.size() * 4, engine::MemoryKind::device, "token mean weights");
    d.upload(*ones_, 0, ones.data(), ones.size() * 4);
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    op_.record(s, in[0].binding, ones_->all(), out[0].binding, p_);
  }

 private:
  MaskedMean op_;
  MaskedMeanPush p_{};
  std::unique_ptr<engine::Buffer> ones_;
};

// concat_last (a [.., C1], b [.., C2]) -> [.., C1 + C2] (C1, C2 multiples of 4).
class ConcatLastOp : public engine::OpKernel {
 public:
  ConcatLastOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    expect_arity(n, 2, 2, 1);
    const TensorDesc &a = in_desc(g, n, 0), &b = in_desc(g, n, 1), &y = out_desc(g, n, 0);
    if (a.rows() != b.rows() || y.rows() != a.rows() || y.last() != a.last() + b.last() || a.last() % 4 || b.last() % 4)
      VMP_FAIL("inputs must have the same rows and widths that are multiples of 4, the output their sum");
    rows_ = static_cast<uint32_t>(a.rows());
    c1_ = a.last();
    c2_ = b.last();
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    const uint32_t w = c1_ + c2_;
    op_.record(s, in[0].binding, out[0].binding, CopyRowsPush{1, rows_, c1_, 0, 0, c1_, 0, 0, w});
    op_.record(s, in[1].binding, out[0].binding, CopyRowsPush{1, rows_, c2_, 0, 0, c2_, c1_, 0, w});
  }

 private:
  CopyRows op_;
  uint32_t rows_, c1_, c2_;
};

// gate_mix (xs [F, N, C], xt [F, N, C], gate [F, 2C]) -> [F, N, C].
class GateMixOp : public engine::OpKernel {
 public:
  GateMixOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    expect_arity(n, 3, 3, 1);
    const TensorDesc &xs = in_desc(g, n, 0), &xt = in_desc(g, n, 1), &gt = in_desc(g, n, 2);
    expect_same(xs, xt);
    expect_same(xs, out_desc(g, n, 0));
    if (xs.shape.size() != 3 || gt.rows() != xs.shape[0] || gt.last() != 2 * xs.last())
      VMP_FAIL("xs and xt must be [F, N, C] and the gate [F, 2C]");
    F_ = xs.shape[0];
    N_ = xs.shape[1];
    C_ = xs.last();
    ldg_ = gt.row_stride();
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    op_.record(s, in[0].binding, in[1].binding, in[2].binding, out[0].binding, F_, N_, C_, ldg_);
  }

 private:
  GateMix op_;
  uint32_t F_, N_, C_, ldg_;
};

// concat_tokens (parts...) -> [B, sum L_i, C]: each part [B, L, C], [B, H, W, C] (H*W tokens) or a
// weight [C] / [P, C] broadcast to every sample; concatenated along the token axis in order. Any C:
// whole padded rows are copied.
class ConcatTokensOp : public engine::OpKernel {
 public:
  ConcatTokensOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    if (n.inputs.empty() || n.outputs.size() != 1) VMP_FAIL("takes at least one input and one output");
    const TensorDesc& y = out_desc(g, n, 0);
    if (y.shape.size() != 3) VMP_FAIL("output must be [B, L, C]");
    B_ = y.shape[0];
    C_ = y.last();
    Cp_ = y.row_stride();
    uint32_t at = 0;
    for (size_t i = 0; i < n.inputs.size(); ++i) {
      const TensorDesc& x = in_desc(g, n, i);
      if (x.last() != C_) VMP_FAIL("input '" + x.name + "' has another channel count");
      Part p;
      p.broadcast = x.role == engine::Role::weight;
      if (p.broadcast) {
        p.tokens = x.shape.size() == 2 ? x.shape[0] : 1;
      } else {
        if (x.shape.empty() || x.shape[0] != B_) VMP_FAIL("input '" + x.name + "' has another batch");
        p.tokens = static_cast<uint32_t>(x.rows() / B_);
      }
      p.first = at;
      at += p.tokens;
      parts_.push_back(p);
    }
    if (at != y.shape[1]) VMP_FAIL("the parts hold " + std::to_string(at) + " tokens, the output " + std::to_string(y.shape[1]));
    L_ = at;
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    for (size_t i = 0; i < parts_.size(); ++i) {
      const Part& p = parts_[i];
      op_.record(s, in[i].binding, out[0].binding,
                 CopyRowsPush{B_, p.tokens, Cp_, 0, p.broadcast ? 0 : p.tokens * Cp_, Cp_, p.first * Cp_, L_ * Cp_, Cp_});
    }
  }

 private:
  struct Part {
    uint32_t tokens = 0, first = 0;
    bool broadcast = false;
  };
  CopyRows op_;
  std::vector<Part> parts_;
  uint32_t B_ = 0, C_ = 0, Cp_ = 0, L_ = 0;
};

// masked_mean (x [B*T, .., C] with attr frames = T, valid [B, T] (1 = real)) -> [B, C].
class MaskedMeanOp : public engine::OpKernel {
 public:
  MaskedMeanOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    expect_arity(n, 2, 2, 1);
    const TensorDesc &x = in_desc(g, n, 0), &m = in_desc(g, n, 1), &y = out_desc(g, n, 0);
    const uint32_t T = static_cast<uint32_t>(n.attrs.number("frames", 0));
    if (T == 0 || x.rows() % T || x.last() % 4) VMP_FAIL("x must hold B*T rows of C (a multiple of 4), attr frames = T");
    const uint32_t B = static_cast<uint32_t>(x.rows() / T);
    if (m.shape != std::vector<uint32_t>{B, T} || m.row_stride() != T) VMP_FAIL("valid must be [B, T] with T a multiple of 4");
    if (y.rows() != B || y.last() != x.last()) VMP_FAIL("output must be [B, C]");
    p_ = MaskedMeanPush{B, T, x.last(), T * x.last(), x.last()};
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    op_.record(s, in[0].binding, in[1].binding, out[0].binding, p_);
  }

 private:
  MaskedMean op_;
  MaskedMeanPush p_{};
};

// add_video_embeddings (x [B*T, 1 + levels*P, C], level [levels, C], pos [P, C], temp [Tmax, C])
// -> x + embeddings: token 0 (cls) gets temp[t]; token 1 + l*P + p gets level[l] + pos[p] + temp[t]
// (the video encoder's learned level, position and time embeddings); attr frames = T <= Tmax. The
// [T, L, C] sum is built once at compile time.
class AddVideoEmbeddingsOp : public engine::OpKernel {
 public:
  AddVideoEmbeddingsOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    expect_arity(n, 4, 4, 1);
    const TensorDesc &x = in_desc(g, n, 0), &lv = in_desc(g, n, 1), &ps = in_desc(g, n, 2), &tm = in_desc(g, n, 3);
    expect_same(x, out_desc(g, n, 0));
    T_ = static_cast<uint32_t>(n.attrs.number("frames", 0));
    C_ = x.last();
    levels_ = lv.shape.at(0);
    P_ = ps.shape.at(0);
    if (x.shape.size() != 3 || T_ == 0 || x.shape[0] % T_ || x.shape[1] != 1 + levels_ * P_ || C_ % 4 ||
        lv.last() != C_ || ps.last() != C_ || tm.last() != C_ || tm.shape.at(0) < T_)
      VMP_FAIL("x must be [B*T, 1 + levels*P, C] and the tables [levels, C], [P, C], [Tmax >= T, C]");
    n_ = static_cast<uint32_t>(x.elements());
  }
  bool owns_weights() const override { return true; }
  void load_weights(engine::Device& d, const std::function<std::vector<float>(size_t)>& fetch) override {
    const auto lv = fetch(1), ps = fetch(2), tm = fetch(3);
    const uint32_t L = 1 + levels_ * P_;
    std::vector<float> table(size_t(T_) * L * C_);
    for (uint32_t t = 0; t < T_; ++t)
      for (uint32_t k = 0; k < L; ++k)
        for (uint32_t c = 0; c < C_; ++c) {
          float v = tm[size_t(t) * C_ + c];
          if (k > 0) v += lv[size_t((k - 1) / P_) * C_ + c] + ps[size_t((k - 1) % P_) * C_ + c];
          table[(size_t(t) * L + k) * C_ + c] = v;
        }
    table_ = std::make_unique<engine::Buffer>(d, table.size() * 4, engine::MemoryKind::device, "video embeddings");
    d.upload(*table_, 0, table.data(), table.size() * 4);
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    op_.record(s, in[0].binding, table_->all(), out[0].binding, n_, static_cast<uint32_t>(table_->size() / 4), 0);
  }
  int in_place_input() const override { return 0; }

 private:
  AddBroadcast op_;
  uint32_t T_ = 0, C_ = 0, levels_ = 0, P_ = 0, n_ = 0;
  std::unique_ptr<engine::Buffer> table_;
};

}  // namespace

void register_sequence_ops(engine::OpRegistry& r) {
  // Each op's attribute keys (numbers, then text): what its constructor reads, nothing else.
  r.add("prepend", factory<PrependOp>());
  r.add("rows", factory<RowsOp>(), {{"start"}, {}});
  r.add("add_positional", factory<AddPositionalOp>(), {{"offset"}, {}});
  r.add("positional_queries", factory<PositionalQueriesOp>());
  r.add("token_mean", factory<TokenMeanOp>());
  r.add("concat_last", factory<ConcatLastOp>());
  r.add("gate_mix", factory<GateMixOp>());
  r.add("concat_tokens", factory<ConcatTokensOp>());
  r.add("masked_mean", factory<MaskedMeanOp>(), {{"frames"}, {}});
  r.add("add_video_embeddings", factory<AddVideoEmbeddingsOp>(), {{"frames"}, {}});
}

}  // namespace kernels
