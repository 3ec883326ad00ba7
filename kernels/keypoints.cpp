// SPDX-License-Identifier: MIT
#include "kernels/keypoints.h"

#include <string>

#include "kernels/gemm.h"
#include "kernels/launch.h"
#include "kernels/op_adapter.h"
#include "vmp_shaders.h"

namespace kernels {

using engine::BindingKind;

HeatmapKeypoints::HeatmapKeypoints(engine::Device& d)
    : device_(d),
      pipeline_(elementwise_pipeline(d, shaders::heatmap_keypoints, {BindingKind::texel_r32f, BindingKind::storage},
                                     sizeof(HeatmapKeypointsPush))) {}

void HeatmapKeypoints::record(engine::Stream& s, const engine::Binding& maps, const engine::Binding& out, uint32_t F,
                              uint32_t H, uint32_t W, uint32_t J, float beta, bool relative, uint32_t ldo) const {
  if (!F || !H || !W || !J) VMP_FAIL("heatmap_keypoints: sizes must be positive");
  if (!ldo) ldo = round_up4(2 * J);
  if (ldo < 2 * J || ldo % 4) VMP_FAIL("heatmap_keypoints: the output row must hold 2 J floats and be a multiple of 4");
  require_floats("heatmap_keypoints", "maps", maps, uint64_t(F) * H * W * round_up4(J));
  require_floats("heatmap_keypoints", "out", out, uint64_t(F) * ldo);
  s.dispatch(pipeline_, {maps, out}, HeatmapKeypointsPush{F, H, W, J, round_up4(J), ldo, relative ? 1u : 0u, beta},
             engine::grid_1d(device_, uint64_t(F) * J, kLocalSize));
}

namespace {

using namespace adapter;

// heatmap_keypoints (maps [F, H, W, J]) -> [F, 2J]: soft-argmax joints; attrs beta, relative (0 or 1).
class HeatmapKeypointsOp : public engine::OpKernel {
 public:
  HeatmapKeypointsOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    expect_arity(n, 1, 1, 1);
    const TensorDesc &m = in_desc(g, n, 0), &y = out_desc(g, n, 0);
    if (m.shape.size() != 4) VMP_FAIL("maps must be [F, H, W, J]");
    F_ = m.shape[0], H_ = m.shape[1], W_ = m.shape[2], J_ = m.shape[3];
    if (y.shape != std::vector<uint32_t>{F_, 2 * J_})
      VMP_FAIL("output '" + y.name + "' must be [" + std::to_string(F_) + ", " + std::to_string(2 * J_) + "]");
    beta_ = static_cast<float>(n.attrs.number("beta", 1));
    relative_ = n.attrs.number("relative", 0) != 0;
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    op_.record(s, in[0].binding, out[0].binding, F_, H_, W_, J_, beta_, relative_);
  }
  double bytes() const override { return 4.0 * F_ * H_ * W_ * round_up4(J_) * (relative_ ? 4 : 2); }

 private:
  HeatmapKeypoints op_;
  uint32_t F_, H_, W_, J_;
  float beta_;
  bool relative_;
};

}  // namespace

void register_keypoints_ops(engine::OpRegistry& r) {
  r.add("heatmap_keypoints", adapter::factory<HeatmapKeypointsOp>(), {{"beta", "relative"}, {}});
}

}  // namespace kernels
