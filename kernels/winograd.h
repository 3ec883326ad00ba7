// SPDX-License-Identifier: MIT
// 3x3 stride-1 convolution by Winograd's minimal filtering F(2x2, 3x3) (Lavin & Gray 2015): each 2x2
// output tile costs 16 multiplies per input-output channel pair instead of 36, i.e. 2.25x fewer
// multiplies than conv2d's direct implicit GEMM, paid for with an input and an output transform that
// move 4x the output's bytes through memory. Three dispatches: input transform
// (shaders/winograd_input.comp), 16 GEMMs in one batched dispatch (kernels::Gemm, B [K, N]), output
// transform with conv2d's epilogue (shaders/winograd_output.comp). Same tensors and epilogue as
// kernels::Conv2d; the weights are transformed once at load time (pack_winograd_weight).
#pragma once
#include <cstdint>
#include <vector>

#include "engine/device.h"
#include "engine/stream.h"
#include "kernels/conv2d.h"
#include "kernels/gemm.h"

namespace kernels {

struct WinogradPush {  // mirrors `Push` in shaders/winograd_input.comp and winograd_output.comp
  uint32_t N, H, W, Cp, Cin, Ho, Wo, tiles_y, tiles_x, pad, Cout, ldo, act, flags;
  float slope, gain;
};
static_assert(sizeof(WinogradPush) == 64, "push block layout");

// Whether a convolution is one Winograd F(2x2, 3x3) computes: 3x3, stride 1, padding 0 or 1.
bool winograd_applies(const Conv2dShape& s);

// Whether conv2d's graph op takes Winograd for this convolution: where it measured faster than the
// direct kernel on lavapipe (vmp_bench kernels, the "winograd" rows) also inside a graph: both channel
// counts >= 256 and >= 256 tiles, and V and M fit one storage binding. At 32-128 channels the 16
// GEMMs' short K and the transforms' traffic cost more than the 2.25x fewer multiplies save; and its
// own two barriers stop independent HRNet branches overlapping, so HRNet-W32 at batch 4 ran 7% slower
// when the 64-tile 256-channel layers took it. VMP_WINOGRAD=off (or 0) in the environment turns it
// off for the whole process (comparisons, a driver it troubles).
bool winograd_preferred(const engine::Caps& caps, const Conv2dShape& s);

// PyTorch's weight [Cout, Cin, 3, 3] -> U = G g G^T per channel pair, as 16 matrices [16][round_up4(Cin)]
// [round_up4(Cout)] (matrix k = 4 i + j holds U[i][j]; padding rows and columns zero), in double.
//   G = [1 0 0; 1/2 1/2 1/2; 1/2 -1/2 1/2; 0 0 1]
std::vector<float> pack_winograd_weight(const float* weight, const Conv2dShape& s);

class WinogradConv3x3 {
 public:
  explicit WinogradConv3x3(engine::Device& device);
  // Bytes of device scratch record() needs for this shape: the transformed input V and the GEMM's
  // products M, both 16 x tiles x channels.
  static uint64_t scratch_bytes(const Conv2dShape& s);
  // Whether V and M each fit what one storage binding may span on this device.
  static bool fits(const engine::Caps& caps, const Conv2dShape& s);
  // x [N, H, W, round_up4(Cin)], weight from pack_winograd_weight, bias [round_up4(Cout)] (optional),
  // residual and out [N, Ho, Wo, round_up4(Cout)], scratch of scratch_bytes(s). Records its own
  // barriers between the three steps.
  void record(engine::Stream& s, const Conv2dShape& shape, const engine::Binding& x, const engine::Binding& weight,
              const engine::Binding* bias, const engine::Binding* residual, const engine::Binding& out,
              const engine::Binding& scratch, const Epilogue& epilogue = {}) const;
  // The direct convolution's multiply-adds (what conv2d would do), for rates comparable with it.
  static double direct_flops(const Conv2dShape& s) { return s.flops(); }

 private:
  engine::Device& device_;
  Gemm gemm_;
};

}  // namespace kernels
