// SPDX-License-Identifier: MIT
#include "kernels/attention.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/error.h"
#include "kernels/launch.h"
#include "kernels/op_adapter.h"
#include "vmp_shaders.h"

namespace kernels {

Attention::Attention(engine::Device& device, const Gemm& gemm, Path path)
    : device_(device), gemm_(gemm), softmax_(device), path_(path) {
  if (subgroup_core_fits(device.caps())) sgs_ = device.caps().subgroup_size;
  if (path_ == Path::fused && !sgs_)
    VMP_FAIL("attention: the fused path needs shuffles and a fixed subgroup size of 8, 16 or 32 (device has " +
             std::to_string(device.caps().subgroup_size) + ")");
}

bool Attention::fused(const AttentionArgs& a) const {
  if (path_ == Path::unfused || !sgs_) return false;
  return a.head_dim <= tiles::kAttentionColumnGroups * 4 * sgs_;
}

void Attention::record(engine::Stream& s, const AttentionArgs& a) const {
  if (!a.batch || !a.heads || !a.q_len || !a.kv_len || !a.head_dim) VMP_FAIL("attention: empty shape");
  if (a.head_dim % 4) VMP_FAIL("attention: head_dim must be a multiple of 4");
  if (a.inner == 0) VMP_FAIL("attention: inner must be at least 1");
  const float scale = a.scale != 0.f ? a.scale : 1.f / std::sqrt(float(a.head_dim));
  if (fused(a)) {
    record_fused(s, a, scale);
  } else {
    if (path_ == Path::fused)
      VMP_FAIL("attention: head_dim " + std::to_string(a.head_dim) + " is past the fused path's " +
               std::to_string(tiles::kAttentionColumnGroups * 4 * sgs_));
    record_unfused(s, a, scale);
  }
}

namespace {

uint32_t batch_stride(const SequenceView& v, uint32_t len) { return v.batch_stride ? v.batch_stride : len * v.ld; }

// The fused shader reads whole texels of every row it touches; the output is written a quad at a time.
void check_sequence(const char* name, const SequenceView& v, const AttentionArgs& a, uint32_t len) {
  const std::string what = std::string("attention: ") + name;
  if (!v.binding.buffer) VMP_FAIL(what + " has no buffer");
  if ((v.offset | v.ld | v.batch_stride | v.inner_stride) & 3u)
    VMP_FAIL(what + ": offset and strides must be multiples of 4 floats");
  if (len > 1 && v.ld < a.heads * a.head_dim) VMP_FAIL(what + ": row stride is shorter than heads * head_dim");
  const uint64_t last = v.offset + uint64_t(a.batch - 1) * batch_stride(v, len) + uint64_t(a.inner - 1) * v.inner_stride +
                        uint64_t(len - 1) * v.ld + uint64_t(a.heads) * a.head_dim;
  if (last > v.binding.range / 4)
    VMP_FAIL(what + " needs " + std::to_string(last) + " floats but its binding holds " + std::to_string(v.binding.range / 4));
}

}  // namespace

void Attention::record_fused(engine::Stream& s, const AttentionArgs& a, float scale) const {
  check_sequence("q", a.q, a, a.q_len);
  check_sequence("k", a.k, a, a.kv_len);
  check_sequence("v", a.v, a, a.kv_len);
  check_sequence("out", a.out, a, a.q_len);
  if (a.key_padding_mask) {
    if (a.mask_ld % 4 || a.mask_ld < a.kv_len) VMP_FAIL("attention: mask row stride must be a multiple of 4 and at least kv_len");
    if (a.key_padding_mask->range < uint64_t(a.batch) * a.mask_ld * 4) VMP_FAIL("attention: mask holds fewer than batch * mask_ld floats");
  }
  // Short sequences and narrow heads take the variants of 2 keys or 2 channels a lane, which do not
  // score or multiply-add the half of a block past its end (the generator: 32 keys of 32 channels).
  const bool short_keys = a.kv_len <= 2 * sgs_, narrow = a.head_dim <= 2 * sgs_;
  const uint32_t groups = narrow ? 1 : (a.head_dim + 4 * sgs_ - 1) / (4 * sgs_);
  const std::string name = "attention_fused_sg" + std::to_string(sgs_) + "_dg" + std::to_string(groups) +
                           (short_keys ? "_k2" : "") + (narrow ? "_c2" : "");
  const engine::SpirvBlob* blob = shaders::find(name);
  if (!blob) VMP_FAIL("attention: no shader variant " + name + " is built (kernels/CMakeLists.txt)");

  AttentionPush p{};
  p.q_len = a.q_len;
  p.kv_len = a.kv_len;
  p.head_dim = a.head_dim;
  p.inner = a.inner;
  p.heads = a.heads;
  p.mask_ld = a.key_padding_mask ? a.mask_ld : 0;
  p.scale = scale;
  p.flags = a.key_padding_mask ? 1u : 0u;
  auto view = [&](const SequenceView& v, uint32_t len) {
    return AttentionPush::View{v.offset, v.ld, batch_stride(v, len), v.inner_stride};
  };
  p.q = view(a.q, a.q_len);
  p.k = view(a.k, a.kv_len);
  p.v = view(a.v, a.kv_len);
  p.o = view(a.out, a.q_len);

  using engine::BindingKind;
  // With or without the mask, fixed per pipeline (common.glsl, vmp_flags).
  const engine::Pipeline& pipe = device_.pipeline(engine::PipelineDesc{
      blob,
      {BindingKind::texel_rgba32f, BindingKind::texel_rgba32f, BindingKind::texel_rgba32f, BindingKind::texel_rgba32f,
       BindingKind::storage},
      sizeof(AttentionPush), {kLocalSize, 1, 1}, epilogue_spec(0, p.flags)});
  // One subgroup a block of query rows of a sequence, kLocalSize / subgroup size of them a workgroup.
  const uint32_t tm = tiles::attention_tile_rows(sgs_), per_group = kLocalSize / sgs_;
  const uint64_t sequences = uint64_t(a.batch) * a.inner * a.heads;
  const uint64_t tasks = sequences * ((a.q_len + tm - 1) / tm), groups_needed = (tasks + per_group - 1) / per_group;
  // The shader numbers every subgroup of the grid in 32 bits (and so the sequences, fewer than the tasks).
  if (groups_needed * per_group > 0xFFFFFFFFu)
    VMP_FAIL("attention: batch * inner * heads * query rows is past the fused path's grid");
  p.sequences = uint32_t(sequences);
  const uint32_t gx = uint32_t(std::min<uint64_t>(groups_needed, 0xFFFF));
  const engine::Groups g{gx, uint32_t((groups_needed + gx - 1) / gx), 1};
  s.dispatch(pipe, {a.q.binding, a.k.binding, a.v.binding, a.key_padding_mask ? *a.key_padding_mask : a.q.binding,
                    a.out.binding},
             p, g);
}

void Attention::record_unfused(engine::Stream& s, const AttentionArgs& a, float scale) const {
  if (a.scores.range < scores_floats(a) * 4) VMP_FAIL("attention: scores scratch is too small");
  const uint32_t lds = round_up4(a.kv_len);

  // scores[b, h, i, j] = scale * q_i . k_j
  GemmShape qk;
  qk.M = a.q_len;
  qk.N = a.kv_len;
  qk.K = a.head_dim;
  qk.batch[0] = a.batch;
  qk.batch[1] = a.inner;
  qk.batch[2] = a.heads;
  const uint32_t per_inner = a.heads * a.q_len * lds;
  MatrixView qv{a.q.binding, a.q.offset, a.q.ld, {batch_stride(a.q, a.q_len), a.q.inner_stride, a.head_dim}};
  MatrixView kv{a.k.binding, a.k.offset, a.k.ld, {batch_stride(a.k, a.kv_len), a.k.inner_stride, a.head_dim}};
  MatrixView sv{a.scores, 0, lds, {a.inner * per_inner, per_inner, a.q_len * lds}};
  Epilogue ep;
  ep.alpha = scale;
  gemm_.record(s, qk, qv, kv, sv, nullptr, nullptr, ep);
  s.barrier();

  softmax_.record(s, a.scores, a.scores, a.batch * a.inner * a.heads * a.q_len, a.kv_len, lds, 1.f,
                  a.key_padding_mask, a.inner * a.heads * a.q_len, a.mask_ld);
  s.barrier();

  // out[b, i, h*dh + d] = sum_j p[b, h, i, j] v[b, j, h*dh + d]
  GemmShape pv;
  pv.M = a.q_len;
  pv.N = a.head_dim;
  pv.K = a.kv_len;
  pv.batch[0] = a.batch;
  pv.batch[1] = a.inner;
  pv.batch[2] = a.heads;
  pv.b_is_kn = true;
  MatrixView vv{a.v.binding, a.v.offset, a.v.ld, {batch_stride(a.v, a.kv_len), a.v.inner_stride, a.head_dim}};
  MatrixView ov{a.out.binding, a.out.offset, a.out.ld, {batch_stride(a.out, a.q_len), a.out.inner_stride, a.head_dim}};
  gemm_.record(s, pv, sv, vv, ov);
}

// The graph ops on these launchers: engine::OpKernel adapters, each with what it computes, and
// their registration, which kernels::register_ops() calls.

namespace {

using namespace adapter;

// What the attention ops share: the GEMM and attention launchers, the head split of C channels,
// the scores scratch and the FLOP count. Subclasses fill a_ and bind q/k/v/out views per record.
class AttentionOpBase : public engine::OpKernel {
 public:
  explicit AttentionOpBase(engine::Device& d) : gemm_(d), attention_(d, gemm_) {}
  uint64_t scratch_bytes() const override { return attention_.scratch_floats(a_) * 4; }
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

}  // namespace

void register_attention_ops(engine::OpRegistry& r) {
  // Each op's attribute keys (numbers, then text): what its constructor reads, nothing else.
  r.add("attention", factory<AttentionOp>(), {{"heads"}, {}});
  r.add("cross_attention", factory<CrossAttentionOp>(), {{"heads"}, {}});
  r.add("temporal_attention", factory<TemporalAttentionOp>(), {{"heads", "frames"}, {}});
}

}  // namespace kernels
