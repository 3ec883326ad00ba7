// SPDX-License-Identifier: MIT
#include "kernels/image.h"

#include "kernels/launch.h"
#include "kernels/op_adapter.h"
#include "vmp_shaders.h"

namespace kernels {

using engine::BindingKind;
constexpr BindingKind kTex = BindingKind::texel_rgba32f;

UpsampleAdd::UpsampleAdd(engine::Device& d) : device_(d) {}

void UpsampleAdd::record(engine::Stream& s, const engine::Binding& a, const engine::Binding& b,
                         const engine::Binding& out, uint32_t N, uint32_t H, uint32_t W, uint32_t C, uint32_t factor,
                         Activation act) const {
  if (!N || !H || !W || !C || !factor || H % factor || W % factor)
    VMP_FAIL("upsample_add: sizes must be positive and divisible by the factor");
  const uint64_t quads = uint64_t(N) * H * W * (round_up4(C) / 4);
  require_floats("upsample_add", "a", a, quads * 4);
  require_floats("upsample_add", "out", out, quads * 4);
  require_floats("upsample_add", "b", b, quads * 4 / (uint64_t(factor) * factor));
  // One pipeline per activation (common.glsl, vmp_act): lavapipe would run every activation's branch.
  const auto& pipeline = elementwise_pipeline(device_, shaders::upsample_add, {kTex, kTex, BindingKind::storage},
                                              sizeof(UpsampleAddPush), epilogue_spec(static_cast<uint32_t>(act), 0));
  s.dispatch(pipeline, {a, b, out}, UpsampleAddPush{N, H, W, round_up4(C) / 4, factor, static_cast<uint32_t>(act)},
             engine::grid_1d(device_, uint64_t(N) * H * W, kLocalSize));
}

AdaptiveAvgPool::AdaptiveAvgPool(engine::Device& d)
    : device_(d), pipeline_(elementwise_pipeline(d, shaders::avgpool, {kTex, BindingKind::storage}, sizeof(AvgPoolPush))) {}

void AdaptiveAvgPool::record(engine::Stream& s, const engine::Binding& x, const engine::Binding& out, uint32_t N,
                             uint32_t H, uint32_t W, uint32_t C, uint32_t Ho, uint32_t Wo) const {
  if (!N || !H || !W || !C || !Ho || !Wo) VMP_FAIL("avgpool: sizes must be positive");
  const uint32_t cq = round_up4(C) / 4;
  require_floats("avgpool", "x", x, uint64_t(N) * H * W * cq * 4);
  require_floats("avgpool", "out", out, uint64_t(N) * Ho * Wo * cq * 4);
  s.dispatch(pipeline_, {x, out}, AvgPoolPush{N, H, W, cq, Ho, Wo}, engine::grid_1d(device_, uint64_t(N) * Ho * Wo * cq, kLocalSize));
}

LayoutConvert::LayoutConvert(engine::Device& d)
    : device_(d),
      pipeline_(elementwise_pipeline(d, shaders::layout_convert, {BindingKind::texel_r32f, BindingKind::storage},
                                     sizeof(LayoutPush))) {}

void LayoutConvert::record(engine::Stream& s, const engine::Binding& in, const engine::Binding& out,
                           const LayoutPush& p) const {
  if (!p.N || !p.C || !p.H || !p.W) VMP_FAIL("layout_convert: sizes must be positive");
  const uint64_t dense = uint64_t(p.N) * p.C * p.H * p.W, padded = uint64_t(p.N) * p.Cp * p.H * p.W;
  require_floats("layout_convert", "input", in, p.to_nhwc4 ? dense : padded);
  require_floats("layout_convert", "output", out, p.to_nhwc4 ? padded : dense);
  s.dispatch(pipeline_, {in, out}, p, engine::grid_1d(device_, p.to_nhwc4 ? padded : dense, kLocalSize));
}

void LayoutConvert::to_nhwc4(engine::Stream& s, const engine::Binding& nchw, const engine::Binding& nhwc4, uint32_t N,
                             uint32_t C, uint32_t H, uint32_t W) const {
  record(s, nchw, nhwc4, LayoutPush{N, C, H, W, round_up4(C), 1});
}

void LayoutConvert::to_nchw(engine::Stream& s, const engine::Binding& nhwc4, const engine::Binding& nchw, uint32_t N,
                            uint32_t C, uint32_t H, uint32_t W) const {
  record(s, nhwc4, nchw, LayoutPush{N, C, H, W, round_up4(C), 0});
}

ImageToTensor::ImageToTensor(engine::Device& d)
    : device_(d),
      pipeline_(elementwise_pipeline(d, shaders::image_to_tensor, {BindingKind::storage, BindingKind::storage},
                                     sizeof(ImagePush))) {}

void ImageToTensor::record(engine::Stream& s, const engine::Binding& bytes, const engine::Binding& out,
                           uint32_t pixels) const {
  if (!pixels) VMP_FAIL("image_to_tensor: no pixels");
  if (bytes.range < (uint64_t(pixels) * 3 + 3) / 4 * 4) VMP_FAIL("image_to_tensor: the byte buffer is too small");
  require_floats("image_to_tensor", "out", out, uint64_t(pixels) * 4);
  s.dispatch(pipeline_, {bytes, out}, ImagePush{pixels}, engine::grid_1d(device_, pixels, kLocalSize));
}

// The graph ops on these launchers: engine::OpKernel adapters, each with what it computes, and
// their registration, which kernels::register_ops() calls.

namespace {

using namespace adapter;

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

}  // namespace

void register_image_ops(engine::OpRegistry& r) {
  // Each op's attribute keys (numbers, then text): what its constructor reads, nothing else.
  r.add("upsample_add", factory<UpsampleAddOp>(), {{}, {"act"}});
  r.add("avgpool", factory<AvgPoolOp>());
}

}  // namespace kernels
