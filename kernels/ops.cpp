// SPDX-License-Identifier: MIT
#include "kernels/ops.h"

#include "engine/device.h"
#include "engine/error.h"
#include "kernels/activation.h"
#include "kernels/attention.h"
#include "kernels/conv2d.h"
#include "kernels/image_ops.h"
#include "kernels/copy.h"
#include "kernels/gemm.h"
#include "kernels/layernorm.h"
#include "kernels/scaled_add.h"
#include "kernels/sequence_ops.h"
#include "kernels/softmax.h"

namespace kernels {
namespace {

using engine::BoundTensor;
using engine::Graph;
using engine::Node;
using engine::TensorDesc;

const TensorDesc& in_desc(const Graph& g, const Node& n, size_t i) { return g.desc(n.inputs.at(i)); }
const TensorDesc& out_desc(const Graph& g, const Node& n, size_t i) { return g.desc(n.outputs.at(i)); }

void expect_arity(const Node& n, size_t min_in, size_t max_in, size_t outs) {
  if (n.inputs.size() < min_in || n.inputs.size() > max_in || n.outputs.size() != outs)
    VMP_FAIL("takes " + std::to_string(min_in) + (max_in != min_in ? ".." + std::to_string(max_in) : "") +
             " inputs and " + std::to_string(outs) + " output(s)");
}

void expect_same(const TensorDesc& a, const TensorDesc& b) {
  if (a.shape != b.shape) VMP_FAIL("'" + a.name + "' and '" + b.name + "' must have the same shape");
}

Epilogue epilogue_of(const Node& n) {
  Epilogue e;
  const std::string act = n.attrs.string("act", "none");
  if (act == "gelu") e.act = Activation::gelu;
  else if (act == "relu") e.act = Activation::relu;
  else if (act == "leaky") e.act = Activation::leaky_gain;
  else if (act != "none") VMP_FAIL("unknown activation '" + act + "'");
  e.slope = static_cast<float>(n.attrs.number("slope", 0.2));
  e.gain = static_cast<float>(n.attrs.number("gain", 1.0));
  return e;
}

// Elementwise ops see a tensor as its padded storage: padding columns are computed too and ignored.
uint32_t storage_floats(const TensorDesc& d) { return static_cast<uint32_t>(d.bytes() / 4); }

class ScaledAddOp : public engine::OpKernel {
 public:
  ScaledAddOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    expect_arity(n, 2, 2, 1);
    expect_same(in_desc(g, n, 0), in_desc(g, n, 1));
    expect_same(in_desc(g, n, 0), out_desc(g, n, 0));
    n_ = storage_floats(in_desc(g, n, 0));
    alpha_ = static_cast<float>(n.attrs.number("alpha", 1));
    beta_ = static_cast<float>(n.attrs.number("beta", 1));
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    op_.record(s, in[0].binding, in[1].binding, out[0].binding, n_, alpha_, beta_);
  }
  double flops() const override { return ScaledAdd::flops(n_); }
  double bytes() const override { return ScaledAdd::bytes(n_); }
  int in_place_input() const override { return 0; }

 private:
  ScaledAdd op_;
  uint32_t n_;
  float alpha_, beta_;
};

class CopyOp : public engine::OpKernel {
 public:
  CopyOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    expect_arity(n, 1, 1, 1);
    expect_same(in_desc(g, n, 0), out_desc(g, n, 0));
    n_ = storage_floats(in_desc(g, n, 0));
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    op_.record(s, in[0].binding, out[0].binding, n_);
  }
  double bytes() const override { return Copy::bytes(n_); }

 private:
  Copy op_;
  uint32_t n_;
};

class ActivationGraphOp : public engine::OpKernel {
 public:
  ActivationGraphOp(engine::Device& d, const Graph& g, const Node& n) : op_(d), e_(epilogue_of(n)) {
    expect_arity(n, 1, 1, 1);
    expect_same(in_desc(g, n, 0), out_desc(g, n, 0));
    n_ = storage_floats(in_desc(g, n, 0));
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    op_.record(s, in[0].binding, out[0].binding, n_, e_);
  }
  double bytes() const override { return ActivationOp::bytes(n_); }
  int in_place_input() const override { return 0; }

 private:
  ActivationOp op_;
  Epilogue e_;
  uint32_t n_;
};

// linear: attrs act/slope/gain, alpha (scales x . W^T before the bias: StyleGAN's weight gain),
// residual, and row_start/rows to use only rows [row_start, row_start + rows) of W and b (PyTorch's
// packed in_proj_weight: q rows, or k and v rows, for cross-attention).
class LinearOp : public engine::OpKernel {
 public:
  LinearOp(engine::Device& d, const Graph& g, const Node& n) : gemm_(d), e_(epilogue_of(n)) {
    residual_ = n.attrs.number("residual", 0) != 0;
    e_.alpha = static_cast<float>(n.attrs.number("alpha", 1.0));
    expect_arity(n, 2, 4, 1);
    const TensorDesc &x = in_desc(g, n, 0), &w = in_desc(g, n, 1), &y = out_desc(g, n, 0);
    if (w.role != engine::Role::weight || w.shape.size() != 2) VMP_FAIL("input 1 must be a 2-D weight [out, in]");
    in_ = w.shape[1];
    stored_out_ = w.shape[0];
    row_start_ = static_cast<uint32_t>(n.attrs.number("row_start", 0));
    out_ = static_cast<uint32_t>(n.attrs.number("rows", stored_out_ - row_start_));
    if (row_start_ % 4 || row_start_ + out_ > stored_out_)
      VMP_FAIL("row_start must be a multiple of 4 and row_start + rows within the weight's rows");
    if (x.last() != in_) VMP_FAIL("'" + x.name + "' has " + std::to_string(x.last()) + " features, the weight takes " + std::to_string(in_));
    if (y.last() != out_ || y.rows() != x.rows()) VMP_FAIL("output '" + y.name + "' must be [rows of x, " + std::to_string(out_) + "]");
    size_t extra = n.inputs.size() - 2;
    if (residual_ && extra == 0) VMP_FAIL("residual=1 needs a residual input");
    has_bias_ = extra > (residual_ ? 1u : 0u);
    if (has_bias_ && in_desc(g, n, 2).elements() != stored_out_)
      VMP_FAIL("bias must hold " + std::to_string(stored_out_) + " values");
    if (residual_) expect_same(in_desc(g, n, n.inputs.size() - 1), y);
    rows_ = static_cast<uint32_t>(x.rows());
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    GemmShape sh;
    sh.M = rows_;
    sh.N = out_;
    sh.K = in_;
    sh.b_is_kn = true;
    // The transposed weight is [in, round_up4(stored rows)]: a row slice is a column offset.
    const engine::Binding bias =
        has_bias_ ? engine::Binding{in[2].binding.buffer, in[2].binding.offset + row_start_ * 4ull, out_ * 4ull}
                  : engine::Binding{};
    gemm_.record(s, sh, MatrixView{in[0].binding, 0, round_up4(in_)},
                 MatrixView{in[1].binding, row_start_, round_up4(stored_out_)}, MatrixView{out[0].binding, 0, round_up4(out_)},
                 has_bias_ ? &bias : nullptr, residual_ ? &in.back().binding : nullptr, e_);
  }
  double flops() const override { return 2.0 * rows_ * in_ * out_; }
  engine::WeightLayout weight_layout(size_t i) const override {
    return i == 1 ? engine::WeightLayout::transposed : engine::WeightLayout::natural;
  }

 private:
  Gemm gemm_;
  Epilogue e_;
  uint32_t rows_ = 0, in_ = 0, out_ = 0, stored_out_ = 0, row_start_ = 0;
  bool has_bias_ = false, residual_ = false;
};

// layernorm: attr mode
//   affine (default): (x, gamma [C], beta [C] [, residual])
//   plain / rms:      (x [, residual])         rms = normalize_2nd_moment (eps 1e-8 in StyleGAN)
//   adain:            (x [B, T, C], mod [B, 2C] [, residual]): x_hat (1 + mod[:, :C]) + mod[:, C:]
// and attrs eps, residual.
class LayerNormOp : public engine::OpKernel {
 public:
  LayerNormOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    residual_ = n.attrs.number("residual", 0) != 0;
    const std::string mode = n.attrs.string("mode", "affine");
    if (mode == "affine") args_.mode = NormMode::affine;
    else if (mode == "plain") args_.mode = NormMode::plain;
    else if (mode == "rms") args_.mode = NormMode::rms;
    else if (mode == "adain") args_.mode = NormMode::adain;
    else VMP_FAIL("unknown layernorm mode '" + mode + "'");
    params_ = args_.mode == NormMode::affine ? 2 : args_.mode == NormMode::adain ? 1 : 0;
    const size_t want = 1 + params_ + (residual_ ? 1 : 0);
    expect_arity(n, want, want, 1);
    const TensorDesc& x = in_desc(g, n, 0);
    expect_same(x, out_desc(g, n, 0));
    if (x.last() % 4) VMP_FAIL("layernorm needs a channel count that is a multiple of 4");
    if (args_.mode == NormMode::affine &&
        (in_desc(g, n, 1).elements() != x.last() || in_desc(g, n, 2).elements() != x.last()))
      VMP_FAIL("gamma and beta must hold " + std::to_string(x.last()) + " values");
    if (args_.mode == NormMode::adain) {
      const TensorDesc& m = in_desc(g, n, 1);
      if (x.shape.size() != 3 || m.rows() != x.shape[0] || m.last() != 2 * x.last())
        VMP_FAIL("adain needs x [B, T, C] and a modulation [B, 2C]");
      args_.rows_per_sample = x.shape[1];
      args_.gamma_off = 0;
      args_.beta_off = x.last();
      args_.mod_ld = m.row_stride();
    }
    if (residual_) expect_same(in_desc(g, n, want - 1), x);
    args_.rows = static_cast<uint32_t>(x.rows());
    args_.C = x.last();
    args_.eps = static_cast<float>(n.attrs.number("eps", args_.mode == NormMode::rms ? 1e-8 : 1e-5));
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    LayerNormArgs a = args_;
    a.x = in[0].binding;
    a.out = out[0].binding;
    a.residual = residual_ ? &in.back().binding : nullptr;
    if (params_ == 2) {
      a.gamma = &in[1].binding;
      a.beta = &in[2].binding;
    } else if (params_ == 1) {
      a.gamma = a.beta = &in[1].binding;
    }
    op_.record(s, a);
  }
  double bytes() const override { return LayerNorm::bytes(args_); }

 private:
  LayerNorm op_;
  LayerNormArgs args_;
  size_t params_ = 0;
  bool residual_ = false;
};

class SoftmaxOp : public engine::OpKernel {
 public:
  SoftmaxOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    expect_arity(n, 1, 1, 1);
    const TensorDesc& x = in_desc(g, n, 0);
    expect_same(x, out_desc(g, n, 0));
    rows_ = static_cast<uint32_t>(x.rows());
    L_ = x.last();
    ld_ = x.row_stride();
    scale_ = static_cast<float>(n.attrs.number("scale", 1.0));
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    op_.record(s, in[0].binding, out[0].binding, rows_, L_, ld_, scale_);
  }
  double bytes() const override { return Softmax::bytes(rows_, ld_); }
  int in_place_input() const override { return 0; }

 private:
  Softmax op_;
  uint32_t rows_ = 0, L_ = 0, ld_ = 0;
  float scale_ = 1.f;
};

// What the attention ops share: the GEMM and attention launchers, the head split of C channels,
// the scores scratch and the FLOP count. Subclasses fill a_ and bind q/k/v/out views per record.
class AttentionOpBase : public engine::OpKernel {
 public:
  explicit AttentionOpBase(engine::Device& d) : gemm_(d), attention_(d, gemm_) {}
  uint64_t scratch_bytes() const override { return Attention::scores_floats(a_) * 4; }
  void set_scratch(const engine::Binding& b) override { a_.scores = b; }
  double flops() const override { return Attention::flops(a_); }

 protected:
  // Reads attr heads and splits C channels into heads of a multiple of 4 (into a_ and C_).
  void split_heads(const Node& n, uint32_t C) {
    const uint32_t heads = static_cast<uint32_t>(n.attrs.number("heads", 1));
    if (heads == 0 || C % heads || (C / heads) % 4) VMP_FAIL("channels must split into heads of a multiple of 4");
    a_.heads = heads;
    a_.head_dim = C / heads;
    C_ = C;
  }

  Gemm gemm_;
  Attention attention_;
  AttentionArgs a_;
  uint32_t C_ = 0;
};

// Self-attention over packed projections: qkv [B, T, 3C] (PyTorch's in_proj output, q | k | v) ->
// out [B, T, C]; attr heads; an optional key-padding mask [B, T] (> 0.5 = ignore) as second input.
class AttentionOp : public AttentionOpBase {
 public:
  AttentionOp(engine::Device& d, const Graph& g, const Node& n) : AttentionOpBase(d) {
    expect_arity(n, 1, 2, 1);
    const TensorDesc &qkv = in_desc(g, n, 0), &out = out_desc(g, n, 0);
    if (qkv.shape.size() != 3 || qkv.last() % 3) VMP_FAIL("input must be [batch, tokens, 3 * channels]");
    const uint32_t C = qkv.last() / 3;
    split_heads(n, C);
    if (out.shape != std::vector<uint32_t>{qkv.shape[0], qkv.shape[1], C}) VMP_FAIL("output must be [batch, tokens, channels]");
    has_mask_ = n.inputs.size() == 2;
    if (has_mask_ && in_desc(g, n, 1).shape != std::vector<uint32_t>{qkv.shape[0], qkv.shape[1]})
      VMP_FAIL("key-padding mask must be [batch, tokens]");
    a_.batch = qkv.shape[0];
    a_.q_len = a_.kv_len = qkv.shape[1];
    mask_ld_ = has_mask_ ? in_desc(g, n, 1).row_stride() : 0;
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    AttentionArgs a = a_;
    a.q = {in[0].binding, 0, 3 * C_};
    a.k = {in[0].binding, C_, 3 * C_};
    a.v = {in[0].binding, 2 * C_, 3 * C_};
    a.out = {out[0].binding, 0, C_};
    a.key_padding_mask = has_mask_ ? &in[1].binding : nullptr;
    a.mask_ld = mask_ld_;
    attention_.record(s, a);
  }

 private:
  uint32_t mask_ld_ = 0;
  bool has_mask_ = false;
};

// conv2d (x [N, H, W, Cin], weight [Cout, Cin, KH, KW] [, bias [Cout]] [, bn gamma, beta, mean, var]
// [, residual [N, Ho, Wo, Cout]]) -> [N, Ho, Wo, Cout]; attrs stride, pad, act, act_after_residual,
// bias, bn, eps, residual. Batch-norm is folded and the weight packed once, at compile time.
class Conv2dOp : public engine::OpKernel {
 public:
  Conv2dOp(engine::Device& d, const Graph& g, const Node& n) : conv_(d), e_(epilogue_of(n)) {
    has_bias_ = n.attrs.number("bias", 0) != 0;
    has_bn_ = n.attrs.number("bn", 0) != 0;
    has_res_ = n.attrs.number("residual", 0) != 0;
    const size_t want = 2 + (has_bias_ ? 1 : 0) + (has_bn_ ? 4 : 0) + (has_res_ ? 1 : 0);
    expect_arity(n, want, want, 1);
    const TensorDesc& y = out_desc(g, n, 0);
    s_ = conv2d_node_shape(g, n);
    if (y.shape != std::vector<uint32_t>{s_.N, s_.Ho(), s_.Wo(), s_.Cout})
      VMP_FAIL("output '" + y.name + "' must be [" + std::to_string(s_.N) + ", " + std::to_string(s_.Ho()) + ", " +
               std::to_string(s_.Wo()) + ", " + std::to_string(s_.Cout) + "]");
    if (has_res_) expect_same(in_desc(g, n, want - 1), y);
    e_.act_after_residual = n.attrs.number("act_after_residual", 0) != 0;
    eps_ = static_cast<float>(n.attrs.number("eps", 1e-5));
  }
  bool owns_weights() const override { return true; }
  void load_weights(engine::Device& d, const std::function<std::vector<float>(size_t)>& fetch) override {
    std::vector<float> w = fetch(1), b;
    size_t next = 2;
    if (has_bias_) b = fetch(next++);
    if (has_bn_) {
      BatchNorm bn;
      bn.gamma = fetch(next);
      bn.beta = fetch(next + 1);
      bn.mean = fetch(next + 2);
      bn.var = fetch(next + 3);
      bn.eps = eps_;
      fold_batchnorm(w, b, bn, s_.Cout);
    }
    const std::vector<float> packed = pack_conv_weight(w.data(), s_);
    weight_ = std::make_unique<engine::Buffer>(d, packed.size() * 4, engine::MemoryKind::device, "conv weight");
    d.upload(*weight_, 0, packed.data(), packed.size() * 4);
    if (!b.empty()) {
      b.resize(round_up4(s_.Cout), 0.f);
      bias_ = std::make_unique<engine::Buffer>(d, b.size() * 4, engine::MemoryKind::device, "conv bias");
      d.upload(*bias_, 0, b.data(), b.size() * 4);
    }
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    const engine::Binding bias = bias_ ? bias_->all() : engine::Binding{};
    conv_.record(s, s_, in[0].binding, weight_->all(), bias_ ? &bias : nullptr, has_res_ ? &in.back().binding : nullptr,
                 out[0].binding, e_);
  }
  double flops() const override { return s_.flops(); }

 private:
  Conv2d conv_;
  Epilogue e_;
  Conv2dShape s_;
  float eps_ = 1e-5f;
  bool has_bias_ = false, has_bn_ = false, has_res_ = false;
  std::unique_ptr<engine::Buffer> weight_, bias_;
};

// upsample_add (a [N, H, W, C], b [N, H/f, W/f, C]) -> act(a + nearest_upsample(b)); attr act.
class UpsampleAddOp : public engine::OpKernel {
 public:
  UpsampleAddOp(engine::Device& d, const Graph& g, const Node& n) : op_(d), act_(epilogue_of(n).act) {
    expect_arity(n, 2, 2, 1);
    const TensorDesc &a = in_desc(g, n, 0), &b = in_desc(g, n, 1);
    expect_same(a, out_desc(g, n, 0));
    if (a.shape.size() != 4 || b.shape.size() != 4 || a.shape[3] != b.shape[3] || a.shape[0] != b.shape[0] ||
        a.shape[1] % b.shape[1] || a.shape[1] / b.shape[1] != a.shape[2] / b.shape[2] || a.shape[2] % b.shape[2])
      VMP_FAIL("b must be a by an integer factor smaller, same batch and channels");
    N_ = a.shape[0];
    H_ = a.shape[1];
    W_ = a.shape[2];
    C_ = a.shape[3];
    f_ = a.shape[1] / b.shape[1];
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    op_.record(s, in[0].binding, in[1].binding, out[0].binding, N_, H_, W_, C_, f_, act_);
  }
  double bytes() const override { return 4.0 * N_ * H_ * W_ * round_up4(C_) * (2.0 + 1.0 / (f_ * f_)); }
  int in_place_input() const override { return 0; }

 private:
  UpsampleAdd op_;
  Activation act_;
  uint32_t N_, H_, W_, C_, f_;
};

// avgpool (x [N, H, W, C]) -> [N, Ho, Wo, C], adaptive average pooling.
class AvgPoolOp : public engine::OpKernel {
 public:
  AvgPoolOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    expect_arity(n, 1, 1, 1);
    const TensorDesc &x = in_desc(g, n, 0), &y = out_desc(g, n, 0);
    if (x.shape.size() != 4 || y.shape.size() != 4 || x.shape[0] != y.shape[0] || x.shape[3] != y.shape[3])
      VMP_FAIL("x and out must be [N, H, W, C] with the same N and C");
    N_ = x.shape[0];
    H_ = x.shape[1];
    W_ = x.shape[2];
    C_ = x.shape[3];
    Ho_ = y.shape[1];
    Wo_ = y.shape[2];
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    op_.record(s, in[0].binding, out[0].binding, N_, H_, W_, C_, Ho_, Wo_);
  }

 private:
  AdaptiveAvgPool op_;
  uint32_t N_, H_, W_, C_, Ho_, Wo_;
};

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

// cross_attention (q [B, Tq, C], kv [B, Tk, 2C] (k | v)) -> [B, Tq, C]; attr heads.
class CrossAttentionOp : public AttentionOpBase {
 public:
  CrossAttentionOp(engine::Device& d, const Graph& g, const Node& n) : AttentionOpBase(d) {
    expect_arity(n, 2, 2, 1);
    const TensorDesc &q = in_desc(g, n, 0), &kv = in_desc(g, n, 1), &out = out_desc(g, n, 0);
    if (q.shape.size() != 3 || kv.shape.size() != 3 || kv.shape[0] != q.shape[0] || kv.last() != 2 * q.last())
      VMP_FAIL("q must be [B, Tq, C] and kv [B, Tk, 2C]");
    expect_same(q, out);
    split_heads(n, q.last());
    a_.batch = q.shape[0];
    a_.q_len = q.shape[1];
    a_.kv_len = kv.shape[1];
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    AttentionArgs a = a_;
    a.q = {in[0].binding, 0, C_};
    a.k = {in[1].binding, 0, 2 * C_};
    a.v = {in[1].binding, C_, 2 * C_};
    a.out = {out[0].binding, 0, C_};
    attention_.record(s, a);
  }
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

// temporal_attention (qkv [B*T, N, 3C] [, key_padding [B, T]]) -> [B*T, N, C]: for every clip b and
// token n, attention over the clip's T frames (MAED's forward_temporal); attrs heads, frames (T).
class TemporalAttentionOp : public AttentionOpBase {
 public:
  TemporalAttentionOp(engine::Device& d, const Graph& g, const Node& n) : AttentionOpBase(d) {
    expect_arity(n, 1, 2, 1);
    const TensorDesc &qkv = in_desc(g, n, 0), &out = out_desc(g, n, 0);
    const uint32_t T = static_cast<uint32_t>(n.attrs.number("frames", 0));
    if (qkv.shape.size() != 3 || qkv.last() % 3 || T == 0 || qkv.shape[0] % T)
      VMP_FAIL("input must be [B*T, N, 3C] with attr frames = T dividing its first axis");
    const uint32_t C = qkv.last() / 3, N = qkv.shape[1];
    split_heads(n, C);
    if (out.shape != std::vector<uint32_t>{qkv.shape[0], N, C}) VMP_FAIL("output must be [B*T, N, C]");
    has_mask_ = n.inputs.size() == 2;
    if (has_mask_ && in_desc(g, n, 1).shape != std::vector<uint32_t>{qkv.shape[0] / T, T})
      VMP_FAIL("key-padding mask must be [B, T]");
    a_.batch = qkv.shape[0] / T;
    a_.inner = N;
    a_.q_len = a_.kv_len = T;
    N_ = N;
    mask_ld_ = has_mask_ ? in_desc(g, n, 1).row_stride() : 0;
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    AttentionArgs a = a_;
    const uint32_t row = N_ * 3 * C_, clip = a.q_len * row;  // frame t of token n: row (b*T + t)*N + n
    a.q = {in[0].binding, 0, row, clip, 3 * C_};
    a.k = {in[0].binding, C_, row, clip, 3 * C_};
    a.v = {in[0].binding, 2 * C_, row, clip, 3 * C_};
    a.out = {out[0].binding, 0, N_ * C_, a.q_len * N_ * C_, C_};
    a.key_padding_mask = has_mask_ ? &in[1].binding : nullptr;
    a.mask_ld = mask_ld_;
    attention_.record(s, a);
  }

 private:
  uint32_t N_ = 0, mask_ld_ = 0;
  bool has_mask_ = false;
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
// weight [C] / [P, C] broadcast to every sample; concatenated along the token axis in order.
class ConcatTokensOp : public engine::OpKernel {
 public:
  ConcatTokensOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    if (n.inputs.empty() || n.outputs.size() != 1) VMP_FAIL("takes at least one input and one output");
    const TensorDesc& y = out_desc(g, n, 0);
    if (y.shape.size() != 3 || y.last() % 4) VMP_FAIL("output must be [B, L, C] with C a multiple of 4");
    B_ = y.shape[0];
    C_ = y.last();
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
                 CopyRowsPush{B_, p.tokens, C_, 0, p.broadcast ? 0 : p.tokens * C_, C_, p.first * C_, L_ * C_, C_});
    }
  }

 private:
  struct Part {
    uint32_t tokens = 0, first = 0;
    bool broadcast = false;
  };
  CopyRows op_;
  std::vector<Part> parts_;
  uint32_t B_ = 0, C_ = 0, L_ = 0;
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

template <class Op>
engine::OpFactory factory() {
  return [](engine::Device& d, const Graph& g, const Node& n) -> std::unique_ptr<engine::OpKernel> {
    return std::make_unique<Op>(d, g, n);
  };
}

}  // namespace

Conv2dShape conv2d_node_shape(const Graph& g, const Node& n) {
  if (n.inputs.size() < 2) VMP_FAIL("conv2d takes x and a weight");
  const TensorDesc &x = in_desc(g, n, 0), &w = in_desc(g, n, 1);
  if (x.shape.size() != 4 || w.shape.size() != 4) VMP_FAIL("x must be [N, H, W, C] and the weight [Cout, Cin, KH, KW]");
  Conv2dShape s;
  s.N = x.shape[0];
  s.H = x.shape[1];
  s.W = x.shape[2];
  s.Cin = x.shape[3];
  s.Cout = w.shape[0];
  s.KH = w.shape[2];
  s.KW = w.shape[3];
  s.stride = static_cast<uint32_t>(n.attrs.number("stride", 1));
  s.pad = static_cast<uint32_t>(n.attrs.number("pad", s.KH / 2));
  if (w.shape[1] != s.Cin)
    VMP_FAIL("weight takes " + std::to_string(w.shape[1]) + " input channels, x has " + std::to_string(s.Cin));
  if (s.stride == 0 || s.H + 2 * s.pad < s.KH || s.W + 2 * s.pad < s.KW) VMP_FAIL("kernel, stride or padding out of range");
  return s;
}

void register_ops(engine::OpRegistry& r) {
  // Each op's attribute keys (numbers, then text): what its constructor reads, nothing else.
  r.add("scaled_add", factory<ScaledAddOp>(), {{"alpha", "beta"}, {}});
  r.add("copy", factory<CopyOp>());
  r.add("activation", factory<ActivationGraphOp>(), {{"slope", "gain"}, {"act"}});
  r.add("linear", factory<LinearOp>(), {{"slope", "gain", "alpha", "residual", "row_start", "rows"}, {"act"}});
  r.add("layernorm", factory<LayerNormOp>(), {{"eps", "residual"}, {"mode"}});
  r.add("softmax", factory<SoftmaxOp>(), {{"scale"}, {}});
  r.add("attention", factory<AttentionOp>(), {{"heads"}, {}});
  r.add("conv2d", factory<Conv2dOp>(),
        {{"slope", "gain", "act_after_residual", "bias", "bn", "eps", "residual", "stride", "pad"}, {"act"}});
  r.add("upsample_add", factory<UpsampleAddOp>(), {{}, {"act"}});
  r.add("avgpool", factory<AvgPoolOp>());
  r.add("prepend", factory<PrependOp>());
  r.add("rows", factory<RowsOp>(), {{"start"}, {}});
  r.add("add_positional", factory<AddPositionalOp>(), {{"offset"}, {}});
  r.add("cross_attention", factory<CrossAttentionOp>(), {{"heads"}, {}});
  r.add("positional_queries", factory<PositionalQueriesOp>());
  r.add("temporal_attention", factory<TemporalAttentionOp>(), {{"heads", "frames"}, {}});
  r.add("token_mean", factory<TokenMeanOp>());
  r.add("concat_last", factory<ConcatLastOp>());
  r.add("gate_mix", factory<GateMixOp>());
  r.add("concat_tokens", factory<ConcatTokensOp>());
  r.add("masked_mean", factory<MaskedMeanOp>(), {{"frames"}, {}});
  r.add("add_video_embeddings", factory<AddVideoEmbeddingsOp>(), {{"frames"}, {}});
}

const engine::OpRegistry& all_ops() {
  static const engine::OpRegistry registry = [] {
    engine::OpRegistry r;
    register_ops(r);
    return r;
  }();
  return registry;
}

}  // namespace kernels
