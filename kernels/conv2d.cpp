// SPDX-License-Identifier: MIT
#include "kernels/conv2d.h"

#include <cmath>
#include <string>

#include "engine/error.h"
#include "kernels/launch.h"
#include "vmp_shaders.h"

namespace kernels {

using engine::BindingKind;

std::vector<float> pack_conv_weight(const float* w, const Conv2dShape& s) {
  const uint32_t cp = round_up4(s.Cin), ld = round_up4(s.Cout);
  std::vector<float> b(size_t(s.KH) * s.KW * cp * ld, 0.f);
  for (uint32_t co = 0; co < s.Cout; ++co)
    for (uint32_t ci = 0; ci < s.Cin; ++ci)
      for (uint32_t ky = 0; ky < s.KH; ++ky)
        for (uint32_t kx = 0; kx < s.KW; ++kx) {
          const size_t k = (size_t(ky) * s.KW + kx) * cp + ci;
          b[k * ld + co] = w[((size_t(co) * s.Cin + ci) * s.KH + ky) * s.KW + kx];
        }
  return b;
}

void fold_batchnorm(std::vector<float>& weight, std::vector<float>& bias, const BatchNorm& bn, uint32_t cout) {
  if (bn.gamma.size() != cout || bn.beta.size() != cout || bn.mean.size() != cout || bn.var.size() != cout)
    VMP_FAIL("fold_batchnorm: batch-norm parameters must hold one value per output channel");
  if (weight.size() % cout) VMP_FAIL("fold_batchnorm: weight size is not a multiple of the output channels");
  if (bias.empty()) bias.assign(cout, 0.f);
  const size_t per = weight.size() / cout;
  for (uint32_t co = 0; co < cout; ++co) {
    const double scale = double(bn.gamma[co]) / std::sqrt(double(bn.var[co]) + double(bn.eps));
    for (size_t i = 0; i < per; ++i) weight[co * per + i] = static_cast<float>(weight[co * per + i] * scale);
    bias[co] = static_cast<float>((double(bias[co]) - bn.mean[co]) * scale + bn.beta[co]);
  }
}

Conv2d::Conv2d(engine::Device& device, Variant variant) : device_(device), variant_(variant) {
  if (variant_ == Variant::automatic) variant_ = subgroup_core_fits(device.caps()) ? Variant::subgroup : Variant::simple;
  if (variant_ == Variant::subgroup) {
    if (!subgroup_core_fits(device.caps())) VMP_FAIL("conv2d: the subgroup variant needs shuffles and subgroups of 8, 16 or 32");
    sgs_ = device.caps().subgroup_size;
  }
}

void Conv2d::record(engine::Stream& s, const Conv2dShape& sh, const engine::Binding& x, const engine::Binding& w,
                    const engine::Binding* bias, const engine::Binding* residual, const engine::Binding& out,
                    const Epilogue& ep) const {
  if (!sh.N || !sh.H || !sh.W || !sh.Cin || !sh.Cout || !sh.KH || !sh.KW || !sh.stride)
    VMP_FAIL("conv2d: every dimension must be positive");
  if (sh.H + 2 * sh.pad < sh.KH || sh.W + 2 * sh.pad < sh.KW) VMP_FAIL("conv2d: kernel larger than the padded input");
  const uint32_t cp = round_up4(sh.Cin), ldo = round_up4(sh.Cout);
  const uint64_t M = uint64_t(sh.N) * sh.Ho() * sh.Wo();
  require_floats("conv2d", "x", x, uint64_t(sh.N) * sh.H * sh.W * cp);
  require_floats("conv2d", "weight", w, uint64_t(sh.KH) * sh.KW * cp * ldo);
  require_floats("conv2d", "out", out, (M - 1) * ldo + sh.Cout);
  if (bias) require_floats("conv2d", "bias", *bias, sh.Cout);
  if (residual) require_floats("conv2d", "residual", *residual, (M - 1) * ldo + sh.Cout);
  Conv2dPush p{sh.N, sh.H, sh.W, cp, sh.Cin, sh.Ho(), sh.Wo(), sh.Cout, ldo, sh.KH, sh.KW, sh.stride, sh.pad,
               0, static_cast<uint32_t>(ep.act), (bias ? 1u : 0u) | (residual ? 2u : 0u) | (ep.act_after_residual ? 4u : 0u), ep.slope, ep.gain};
  engine::PipelineDesc desc;
  desc.bindings = {BindingKind::texel_rgba32f, BindingKind::texel_rgba32f, BindingKind::texel_rgba32f,
                   BindingKind::texel_rgba32f, BindingKind::storage};
  desc.push_bytes = sizeof(Conv2dPush);
  desc.local_size = {kLocalSize, 1, 1};
  engine::Groups g;
  if (variant_ == Variant::subgroup) {
    const bool ragged = sh.Cin % 4 != 0;
    // The variants shaders/CMakeLists.txt declares: by subgroup size and ragged input channels.
    const std::string name = "conv2d_sg" + std::to_string(sgs_) + (ragged ? "_ragged" : "");
    desc.spirv = shaders::find(name);
    if (!desc.spirv) VMP_FAIL("conv2d: no shader variant " + name + " is built (shaders/CMakeLists.txt)");
    const SubgroupTiling t = subgroup_tiling(sgs_, M, sh.Cout);
    p.wn = t.wn;
    if (t.groups_y > device_.caps().max_group_count[1]) VMP_FAIL("conv2d: too many output pixels for one dispatch");
    g = {t.groups_x, static_cast<uint32_t>(t.groups_y), 1};
  } else {
    desc.spirv = &shaders::conv2d_simple;
    if (M > device_.caps().max_group_count[1]) VMP_FAIL("conv2d: too many output pixels for one dispatch");
    g = {(sh.Cout + kLocalSize - 1) / kLocalSize, static_cast<uint32_t>(M), 1};
  }
  s.dispatch(device_.pipeline(desc), {x, w, bias ? *bias : x, residual ? *residual : x, out}, p, g);
}

}  // namespace kernels
