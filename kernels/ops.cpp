// SPDX-License-Identifier: MIT
#include "kernels/ops.h"

#include "engine/device.h"
#include "engine/error.h"
#include "kernels/activation.h"
#include "kernels/attention.h"
#include "kernels/copy.h"
#include "kernels/gemm.h"
#include "kernels/layernorm.h"
#include "kernels/scaled_add.h"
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

class LinearOp : public engine::OpKernel {
 public:
  LinearOp(engine::Device& d, const Graph& g, const Node& n) : gemm_(d), e_(epilogue_of(n)) {
    residual_ = n.attrs.number("residual", 0) != 0;
    expect_arity(n, 2, 4, 1);
    const TensorDesc &x = in_desc(g, n, 0), &w = in_desc(g, n, 1), &y = out_desc(g, n, 0);
    if (w.role != engine::Role::weight || w.shape.size() != 2) VMP_FAIL("input 1 must be a 2-D weight [out, in]");
    in_ = w.shape[1];
    out_ = w.shape[0];
    if (x.last() != in_) VMP_FAIL("'" + x.name + "' has " + std::to_string(x.last()) + " features, the weight takes " + std::to_string(in_));
    if (y.last() != out_ || y.rows() != x.rows()) VMP_FAIL("output '" + y.name + "' must be [rows of x, " + std::to_string(out_) + "]");
    size_t extra = n.inputs.size() - 2;
    if (residual_ && extra == 0) VMP_FAIL("residual=1 needs a residual input");
    has_bias_ = extra > (residual_ ? 1u : 0u);
    if (has_bias_ && in_desc(g, n, 2).elements() != out_) VMP_FAIL("bias must hold " + std::to_string(out_) + " values");
    if (residual_) expect_same(in_desc(g, n, n.inputs.size() - 1), y);
    rows_ = static_cast<uint32_t>(x.rows());
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    GemmShape sh;
    sh.M = rows_;
    sh.N = out_;
    sh.K = in_;
    sh.b_is_kn = true;
    gemm_.record(s, sh, MatrixView{in[0].binding, 0, round_up4(in_)}, MatrixView{in[1].binding, 0, round_up4(out_)},
                 MatrixView{out[0].binding, 0, round_up4(out_)}, has_bias_ ? &in[2].binding : nullptr,
                 residual_ ? &in.back().binding : nullptr, e_);
  }
  double flops() const override { return 2.0 * rows_ * in_ * out_; }
  engine::WeightLayout weight_layout(size_t i) const override {
    return i == 1 ? engine::WeightLayout::transposed : engine::WeightLayout::natural;
  }

 private:
  Gemm gemm_;
  Epilogue e_;
  uint32_t rows_ = 0, in_ = 0, out_ = 0;
  bool has_bias_ = false, residual_ = false;
};

class LayerNormOp : public engine::OpKernel {
 public:
  LayerNormOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    residual_ = n.attrs.number("residual", 0) != 0;
    expect_arity(n, residual_ ? 4 : 3, residual_ ? 4 : 3, 1);
    const TensorDesc& x = in_desc(g, n, 0);
    expect_same(x, out_desc(g, n, 0));
    if (in_desc(g, n, 1).elements() != x.last() || in_desc(g, n, 2).elements() != x.last())
      VMP_FAIL("gamma and beta must hold " + std::to_string(x.last()) + " values");
    if (residual_) expect_same(in_desc(g, n, 3), x);
    args_.rows = static_cast<uint32_t>(x.rows());
    args_.C = x.last();
    args_.eps = static_cast<float>(n.attrs.number("eps", 1e-5));
    args_.mode = NormMode::affine;
    if (x.last() % 4) VMP_FAIL("layernorm needs a channel count that is a multiple of 4");
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    LayerNormArgs a = args_;
    a.x = in[0].binding;
    a.out = out[0].binding;
    a.residual = residual_ ? &in[3].binding : nullptr;
    a.gamma = &in[1].binding;
    a.beta = &in[2].binding;
    op_.record(s, a);
  }
  double bytes() const override { return LayerNorm::bytes(args_); }

 private:
  LayerNorm op_;
  LayerNormArgs args_;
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

// Self-attention over packed projections: qkv [B, T, 3C] (PyTorch's in_proj output, q | k | v) ->
// out [B, T, C]; attr heads; an optional key-padding mask [B, T] (> 0.5 = ignore) as second input.
class AttentionOp : public engine::OpKernel {
 public:
  AttentionOp(engine::Device& d, const Graph& g, const Node& n) : gemm_(d), attention_(d, gemm_) {
    expect_arity(n, 1, 2, 1);
    const TensorDesc &qkv = in_desc(g, n, 0), &out = out_desc(g, n, 0);
    if (qkv.shape.size() != 3 || qkv.last() % 3) VMP_FAIL("input must be [batch, tokens, 3 * channels]");
    const uint32_t C = qkv.last() / 3, heads = static_cast<uint32_t>(n.attrs.number("heads", 1));
    if (heads == 0 || C % heads || (C / heads) % 4) VMP_FAIL("channels must split into heads of a multiple of 4");
    if (out.shape != std::vector<uint32_t>{qkv.shape[0], qkv.shape[1], C}) VMP_FAIL("output must be [batch, tokens, channels]");
    has_mask_ = n.inputs.size() == 2;
    if (has_mask_ && in_desc(g, n, 1).shape != std::vector<uint32_t>{qkv.shape[0], qkv.shape[1]})
      VMP_FAIL("key-padding mask must be [batch, tokens]");
    a_.batch = qkv.shape[0];
    a_.heads = heads;
    a_.q_len = a_.kv_len = qkv.shape[1];
    a_.head_dim = C / heads;
    C_ = C;
    mask_ld_ = has_mask_ ? in_desc(g, n, 1).row_stride() : 0;
  }
  uint64_t scratch_bytes() const override { return Attention::scores_floats(a_) * 4; }
  void set_scratch(const engine::Binding& b) override { a_.scores = b; }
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
  double flops() const override { return Attention::flops(a_); }

 private:
  Gemm gemm_;
  Attention attention_;
  AttentionArgs a_;
  uint32_t C_ = 0, mask_ld_ = 0;
  bool has_mask_ = false;
};

template <class Op>
engine::OpFactory factory() {
  return [](engine::Device& d, const Graph& g, const Node& n) -> std::unique_ptr<engine::OpKernel> {
    return std::make_unique<Op>(d, g, n);
  };
}

}  // namespace

void register_ops(engine::OpRegistry& r) {
  r.add("scaled_add", factory<ScaledAddOp>());
  r.add("copy", factory<CopyOp>());
  r.add("activation", factory<ActivationGraphOp>());
  r.add("linear", factory<LinearOp>());
  r.add("layernorm", factory<LayerNormOp>());
  r.add("softmax", factory<SoftmaxOp>());
  r.add("attention", factory<AttentionOp>());
}

}  // namespace kernels
