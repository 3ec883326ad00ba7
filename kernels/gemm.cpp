// SPDX-License-Identifier: MIT
#include "kernels/gemm.h"

#include <algorithm>
#include <string>

#include "engine/error.h"
#include "engine/op.h"
#include "kernels/launch.h"
#include "kernels/op_adapter.h"
#include "vmp_shaders.h"

namespace kernels {

using engine::BindingKind;

namespace {

// Floats a view must cover: the last row of the last batch, read a whole texel at a time.
// Floats a view must cover: up to the end of the last row of the last batch; read-only views are
// fetched a whole texel at a time, so their rows count rounded up to 4.
uint64_t floats_needed(const MatrixView& v, const uint32_t batch[3], uint32_t rows, uint32_t row_floats) {
  uint64_t last = v.offset;
  for (int i = 0; i < 3; ++i) last += uint64_t(batch[i] - 1) * v.batch_stride[i];
  return last + uint64_t(rows - 1) * v.ld + row_floats;
}

void check_view(const char* name, const MatrixView& v, const uint32_t batch[3], uint32_t rows, uint32_t row_floats,
                bool texel) {
  const std::string what = std::string("gemm: ") + name;
  if (!v.binding.buffer) VMP_FAIL(what + " has no buffer");
  if ((v.offset | v.ld | v.batch_stride[0] | v.batch_stride[1] | v.batch_stride[2]) & 3u)
    VMP_FAIL(what + ": offset, row stride and batch strides must be multiples of 4 floats");
  if (rows > 1 && v.ld < row_floats) VMP_FAIL(what + ": row stride " + std::to_string(v.ld) + " < row length " + std::to_string(row_floats));
  const uint64_t have = texel ? (v.binding.range + 15) / 16 * 4 : v.binding.range / 4;
  const uint64_t need = floats_needed(v, batch, rows, texel ? round_up4(row_floats) : row_floats);
  if (need > have)
    VMP_FAIL(what + " needs " + std::to_string(need) + " floats but its binding holds " + std::to_string(have));
}

}  // namespace

Gemm::Gemm(engine::Device& device, Variant variant) : device_(device), variant_(variant) {
  const engine::Caps& caps = device.caps();
  if (variant_ == Variant::automatic) variant_ = subgroup_core_fits(caps) ? Variant::subgroup : Variant::simple;
  if (variant_ == Variant::subgroup) {
    if (!subgroup_core_fits(caps))
      VMP_FAIL("gemm: the subgroup variant needs shuffles and a fixed subgroup size of 8, 16 or 32 (device has " +
               std::to_string(caps.subgroup_size) + ")");
    sgs_ = caps.subgroup_size;
  }
}

const engine::SpirvBlob* Gemm::blob(bool kn, bool ragged) const {
  if (variant_ == Variant::simple) return &shaders::gemm_simple;
  // The variants kernels/CMakeLists.txt declares: by subgroup size, B layout and ragged K.
  const std::string name = "gemm_sg" + std::to_string(sgs_) + (kn ? "_kn" : "_nk") + (ragged ? "_ragged" : "");
  const engine::SpirvBlob* b = shaders::find(name);
  if (!b) VMP_FAIL("gemm: no shader variant " + name + " is built (kernels/CMakeLists.txt)");
  return b;
}

void Gemm::record(engine::Stream& s, const GemmShape& sh, const MatrixView& a, const MatrixView& b, const MatrixView& c,
                  const engine::Binding* bias, const engine::Binding* residual, const Epilogue& ep) const {
  if (sh.M == 0 || sh.N == 0 || sh.K == 0) VMP_FAIL("gemm: M, N and K must be positive");
  const uint64_t batches = uint64_t(sh.batch[0]) * sh.batch[1] * sh.batch[2];
  if (batches == 0) VMP_FAIL("gemm: batch counts must be positive");
  check_view("A", a, sh.batch, sh.M, sh.K, true);
  if (sh.b_is_kn)
    check_view("B", b, sh.batch, sh.K, sh.N, true);
  else
    check_view("B", b, sh.batch, sh.N, sh.K, true);
  check_view("C", c, sh.batch, sh.M, sh.N, false);
  if (bias && bias->range < uint64_t(sh.N) * 4) VMP_FAIL("gemm: bias binding holds fewer than N floats");
  if (residual && residual->range < c.binding.range) VMP_FAIL("gemm: residual binding is smaller than C's");
  if (ep.act_after_residual && residual && ep.act != Activation::none)
    VMP_FAIL("gemm: an activation after the residual is not supported (conv2d supports it)");

  GemmPush p{};
  p.M = sh.M;
  p.N = sh.N;
  p.K = sh.K;
  p.lda = a.ld;
  p.ldb = b.ld;
  p.ldc = c.ld;
  p.batch1 = sh.batch[1];
  p.batch2 = sh.batch[2];
  for (int i = 0; i < 3; ++i) {
    p.sa[i] = a.batch_stride[i];
    p.sb[i] = b.batch_stride[i];
    p.sc[i] = c.batch_stride[i];
  }
  p.a_off = a.offset;
  p.b_off = b.offset;
  p.c_off = c.offset;
  p.alpha = ep.alpha;
  p.slope = ep.slope;
  p.gain = ep.gain;

  engine::PipelineDesc desc;
  desc.spirv = blob(sh.b_is_kn, sh.K % 4 != 0);
  desc.bindings = {BindingKind::texel_rgba32f, BindingKind::texel_rgba32f, BindingKind::texel_rgba32f,
                   BindingKind::texel_rgba32f, BindingKind::storage};
  desc.push_bytes = sizeof(GemmPush);
  engine::Groups g;
  uint32_t wn = 1;
  desc.local_size = {kLocalSize, 1, 1};
  if (variant_ == Variant::subgroup) {
    const SubgroupTiling t = subgroup_tiling(sgs_, sh.M, sh.N);
    wn = t.wn;
    g = {t.groups_x, static_cast<uint32_t>(t.groups_y), static_cast<uint32_t>(batches)};
  } else {
    g = {(sh.N + kLocalSize - 1) / kLocalSize, sh.M, static_cast<uint32_t>(batches)};
  }
  if (batches > 0xFFFFFFFFu) VMP_FAIL("gemm: too many batches");
  p.wn = wn;
  p.act = static_cast<uint32_t>(ep.act);
  p.flags = (bias ? 1u : 0u) | (residual ? 2u : 0u) | (sh.b_is_kn ? 4u : 0u) | (sh.N % 4 ? 8u : 0u);
  desc.spec = epilogue_spec(p.act, p.flags);
  const engine::Pipeline& pipe = device_.pipeline(desc);
  s.dispatch(pipe, {a.binding, b.binding, bias ? *bias : a.binding, residual ? *residual : a.binding, c.binding}, p, g);
}

void record_linear(const Gemm& gemm, engine::Stream& s, const LinearArgs& x) {
  GemmShape sh;
  sh.M = x.M;
  sh.N = x.N;
  sh.K = x.K;
  MatrixView a{x.x, 0, x.ldx ? x.ldx : round_up4(x.K)};
  MatrixView w{x.weight, 0, x.ldw ? x.ldw : round_up4(x.K)};
  MatrixView y{x.y, 0, x.ldy ? x.ldy : round_up4(x.N)};
  gemm.record(s, sh, a, w, y, x.bias, x.residual, x.epilogue);
}

Linear::Linear(engine::Device& device, const Gemm& gemm, uint32_t in, uint32_t out, const float* weight,
               const float* bias)
    : gemm_(gemm),
      in_(in),
      out_(out),
      weight_t_(device, size_t(in) * round_up4(out) * 4, engine::MemoryKind::device, "linear weight"),
      bias_(device, size_t(round_up4(out)) * 4, engine::MemoryKind::device, "linear bias"),
      has_bias_(bias != nullptr) {
  if (in == 0 || out == 0) VMP_FAIL("linear: in and out must be positive");
  std::vector<float> t = engine::transposed_layout(weight, out, in);  // what the executor does for linear nodes
  device.upload(weight_t_, 0, t.data(), t.size() * 4);
  std::vector<float> b(round_up4(out), 0.f);
  if (bias) std::copy(bias, bias + out, b.begin());
  device.upload(bias_, 0, b.data(), b.size() * 4);
}

void Linear::record(engine::Stream& s, uint32_t rows, const engine::Binding& x, const engine::Binding& y,
                    const Epilogue& epilogue, const engine::Binding* residual, uint32_t ldx, uint32_t ldy) const {
  GemmShape sh;
  sh.M = rows;
  sh.N = out_;
  sh.K = in_;
  sh.b_is_kn = true;
  const engine::Binding b = bias_.all();
  gemm_.record(s, sh, MatrixView{x, 0, ldx ? ldx : round_up4(in_)}, MatrixView{weight_t_.all(), 0, round_up4(out_)},
               MatrixView{y, 0, ldy ? ldy : round_up4(out_)}, has_bias_ ? &b : nullptr, residual, epilogue);
}

// The graph ops on these launchers: engine::OpKernel adapters, each with what it computes, and
// their registration, which kernels::register_ops() calls.

namespace {

using namespace adapter;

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

}  // namespace

void register_gemm_ops(engine::OpRegistry& r) {
  // Each op's attribute keys (numbers, then text): what its constructor reads, nothing else.
  r.add("linear", factory<LinearOp>(), {{"slope", "gain", "alpha", "residual", "row_start", "rows"}, {"act"}});
}

}  // namespace kernels
