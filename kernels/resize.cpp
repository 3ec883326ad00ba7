// SPDX-License-Identifier: MIT
#include "kernels/resize.h"

#include "kernels/gemm.h"
#include "kernels/launch.h"
#include "kernels/op_adapter.h"
#include "vmp_shaders.h"

namespace kernels {

using engine::BindingKind;

UpsampleBilinear::UpsampleBilinear(engine::Device& d)
    : device_(d),
      pipeline_(elementwise_pipeline(d, shaders::upsample_bilinear, {BindingKind::texel_rgba32f, BindingKind::storage},
                                     sizeof(UpsampleBilinearPush))) {}

void UpsampleBilinear::record(engine::Stream& s, const engine::Binding& x, const engine::Binding& out, uint32_t N,
                              uint32_t h, uint32_t w, uint32_t H, uint32_t W, uint32_t C) const {
  if (!N || !h || !w || !H || !W || !C) VMP_FAIL("upsample_bilinear: sizes must be positive");
  const uint32_t cq = round_up4(C) / 4;
  require_floats("upsample_bilinear", "x", x, uint64_t(N) * h * w * cq * 4);
  require_floats("upsample_bilinear", "out", out, uint64_t(N) * H * W * cq * 4);
  s.dispatch(pipeline_, {x, out}, UpsampleBilinearPush{N, h, w, H, W, cq},
             engine::grid_1d(device_, uint64_t(N) * H * W, kLocalSize));
}

namespace {

using namespace adapter;

// upsample_bilinear (x [N, h, w, C]) -> [N, H, W, C] (the output's size), align_corners=False.
class UpsampleBilinearOp : public engine::OpKernel {
 public:
  UpsampleBilinearOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    expect_arity(n, 1, 1, 1);
    const TensorDesc &x = in_desc(g, n, 0), &y = out_desc(g, n, 0);
    if (x.shape.size() != 4 || y.shape.size() != 4 || x.shape[0] != y.shape[0] || x.shape[3] != y.shape[3])
      VMP_FAIL("x and out must be [N, H, W, C] with the same N and C");
    N_ = x.shape[0], h_ = x.shape[1], w_ = x.shape[2], C_ = x.shape[3], H_ = y.shape[1], W_ = y.shape[2];
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    op_.record(s, in[0].binding, out[0].binding, N_, h_, w_, H_, W_, C_);
  }
  double bytes() const override { return 4.0 * N_ * round_up4(C_) * (double(H_) * W_ + double(h_) * w_); }

 private:
  UpsampleBilinear op_;
  uint32_t N_, h_, w_, H_, W_, C_;
};

}  // namespace

void register_resize_ops(engine::OpRegistry& r) { r.add("upsample_bilinear", adapter::factory<UpsampleBilinearOp>()); }

}  // namespace kernels
