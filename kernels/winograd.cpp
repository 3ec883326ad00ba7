// SPDX-License-Identifier: MIT
#include "kernels/winograd.h"

#include <algorithm>
#include <cstdlib>
#include <string>

#include "engine/error.h"
#include "kernels/launch.h"
#include "vmp_shaders.h"

namespace kernels {

using engine::BindingKind;

namespace {

struct Tiles {
  uint32_t y, x;
  uint64_t count;
};
Tiles tiles_of(const Conv2dShape& s) {
  Tiles t{(s.Ho() + 1) / 2, (s.Wo() + 1) / 2, 0};
  t.count = uint64_t(s.N) * t.y * t.x;
  return t;
}

// The M matrices start this far into the scratch: past V, on a boundary every binding offset meets.
// Both are bound at texel-friendly sizes (engine/buffer.h): a view whose size llvmpipe dislikes would
// switch the GEMM to a slower shader variant.
uint64_t inputs_bytes(const Conv2dShape& s) {
  return engine::texel_friendly_bytes(16 * tiles_of(s).count * round_up4(s.Cin) * 4);
}
uint64_t products_bytes(const Conv2dShape& s) {
  return engine::texel_friendly_bytes(16 * tiles_of(s).count * round_up4(s.Cout) * 4);
}
uint64_t products_offset(const Conv2dShape& s) { return (inputs_bytes(s) + 255) / 256 * 256; }

}  // namespace

bool winograd_applies(const Conv2dShape& s) {
  return s.KH == 3 && s.KW == 3 && s.stride == 1 && s.pad <= 1 && s.end() == s.pad && s.H + 2 * s.pad >= 3 && s.W + 2 * s.pad >= 3;
}

std::vector<float> pack_winograd_weight(const float* w, const Conv2dShape& s) {
  if (!winograd_applies(s)) VMP_FAIL("winograd: only 3x3 stride-1 convolutions with padding 0 or 1");
  static const double G[4][3] = {{1, 0, 0}, {0.5, 0.5, 0.5}, {0.5, -0.5, 0.5}, {0, 0, 1}};
  const uint32_t cp = round_up4(s.Cin), ld = round_up4(s.Cout);
  std::vector<float> u(size_t(16) * cp * ld, 0.f);
  for (uint32_t co = 0; co < s.Cout; ++co)
    for (uint32_t ci = 0; ci < s.Cin; ++ci) {
      const float* g = w + (size_t(co) * s.Cin + ci) * 9;
      double gg[4][3];  // G g
      for (int i = 0; i < 4; ++i)
        for (int c = 0; c < 3; ++c) gg[i][c] = G[i][0] * g[c] + G[i][1] * g[3 + c] + G[i][2] * g[6 + c];
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
          const double v = gg[i][0] * G[j][0] + gg[i][1] * G[j][1] + gg[i][2] * G[j][2];  // (G g G^T)[i][j]
          u[(size_t(4 * i + j) * cp + ci) * ld + co] = static_cast<float>(v);
        }
    }
  return u;
}

bool WinogradConv3x3::fits(const engine::Caps& caps, const Conv2dShape& s) {
  const uint64_t most = std::max(inputs_bytes(s), products_bytes(s));
  return most <= caps.max_storage_buffer_range && most / 16 <= caps.max_texel_buffer_elements;
}

bool winograd_preferred(const engine::Caps& caps, const Conv2dShape& s) {
  static const bool switched_off = [] {
    const char* v = std::getenv("VMP_WINOGRAD");
    return v && (std::string(v) == "0" || std::string(v) == "off");
  }();
  return !switched_off && winograd_applies(s) && std::min(s.Cin, s.Cout) >= 256 && tiles_of(s).count >= 256 &&
         WinogradConv3x3::fits(caps, s);
}

WinogradConv3x3::WinogradConv3x3(engine::Device& device) : device_(device), gemm_(device) {}

uint64_t WinogradConv3x3::scratch_bytes(const Conv2dShape& s) {
  return products_offset(s) + products_bytes(s);
}

void WinogradConv3x3::record(engine::Stream& s, const Conv2dShape& sh, const engine::Binding& x,
                             const engine::Binding& w, const engine::Binding* bias, const engine::Binding* residual,
                             const engine::Binding& out, const engine::Binding& scratch, const Epilogue& ep) const {
  if (!winograd_applies(sh)) VMP_FAIL("winograd: only 3x3 stride-1 convolutions with padding 0 or 1");
  if (!sh.N || !sh.H || !sh.W || !sh.Cin || !sh.Cout) VMP_FAIL("winograd: every dimension must be positive");
  const uint32_t cp = round_up4(sh.Cin), ldo = round_up4(sh.Cout);
  const Tiles t = tiles_of(sh);
  const uint64_t M = uint64_t(sh.N) * sh.Ho() * sh.Wo();
  if (!fits(device_.caps(), sh))
    VMP_FAIL("winograd: the transformed tiles of this convolution exceed one storage binding; use conv2d");
  require_floats("winograd", "x", x, uint64_t(sh.N) * sh.H * sh.W * cp);
  require_floats("winograd", "weight", w, uint64_t(16) * cp * ldo);
  require_floats("winograd", "out", out, M * ldo);  // whole rows: the last quad's padding is written as zero
  if (bias) require_floats("winograd", "bias", *bias, sh.Cout);
  if (residual) require_floats("winograd", "residual", *residual, (M - 1) * ldo + sh.Cout);
  if (scratch.range < scratch_bytes(sh))
    VMP_FAIL("winograd: scratch holds " + std::to_string(scratch.range) + " bytes, needs " +
             std::to_string(scratch_bytes(sh)));
  const uint64_t v_bytes = inputs_bytes(sh), m_offset = products_offset(sh), m_bytes = products_bytes(sh);
  const engine::Binding V{scratch.buffer, scratch.offset, v_bytes};
  const engine::Binding Mx{scratch.buffer, scratch.offset + m_offset, m_bytes};

  WinogradPush p{sh.N, sh.H, sh.W, cp, sh.Cin, sh.Ho(), sh.Wo(), t.y, t.x, sh.pad, sh.Cout, ldo,
                 static_cast<uint32_t>(ep.act),
                 (bias ? 1u : 0u) | (residual ? 2u : 0u) | (ep.act_after_residual ? 4u : 0u), ep.slope, ep.gain};
  const auto& input = device_.pipeline(engine::PipelineDesc{
      &shaders::winograd_input, {BindingKind::texel_rgba32f, BindingKind::storage}, sizeof(WinogradPush),
      {kLocalSize, 1, 1}, {}});
  s.dispatch(input, {x, V}, p, engine::grid_1d(device_, t.count * (cp / 4), kLocalSize));
  s.barrier();

  GemmShape g;
  g.M = static_cast<uint32_t>(t.count);
  g.N = sh.Cout;
  g.K = cp;
  g.batch[0] = 16;
  g.b_is_kn = true;
  MatrixView a{V, 0, cp, {static_cast<uint32_t>(t.count * cp), 0, 0}};
  MatrixView b{w, 0, ldo, {cp * ldo, 0, 0}};
  MatrixView c{Mx, 0, ldo, {static_cast<uint32_t>(t.count * ldo), 0, 0}};
  gemm_.record(s, g, a, b, c);
  s.barrier();

  const auto& output = device_.pipeline(engine::PipelineDesc{
      &shaders::winograd_output,
      {BindingKind::texel_rgba32f, BindingKind::texel_rgba32f, BindingKind::texel_rgba32f, BindingKind::storage},
      sizeof(WinogradPush), {kLocalSize, 1, 1}, epilogue_spec(p.act, p.flags)});
  s.dispatch(output, {Mx, bias ? *bias : Mx, residual ? *residual : Mx, out}, p,
             engine::grid_1d(device_, t.count * (ldo / 4), kLocalSize));
}

}  // namespace kernels
