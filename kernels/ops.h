// SPDX-License-Identifier: MIT
// The kernels as graph ops. The engine knows no op by name: register_ops() tells it these.
//   scaled_add  (x, y) -> out                 attrs alpha, beta          same shapes; may run in place
//   copy        (x) -> out
//   activation  (x) -> out                    attrs act (gelu|relu|leaky), slope, gain
//   linear      (x [.., in], W [out, in] [, b [out]] [, residual]) -> y [.., out]
//               attrs act, slope, gain, alpha, residual (1: the last input is added after the
//               activation), row_start / rows (use a row slice of W and b)
//   layernorm   (x [.., C], ...) -> out   attr mode affine (gamma, beta) | plain | rms | adain (mod [B, 2C]),
//               attrs eps, residual
//   softmax     (x [.., L]) -> out            attr scale
//   attention   (qkv [B, T, 3C] [, key_padding_mask [B, T]]) -> out [B, T, C]   attr heads
//   conv2d      (x [N, H, W, Cin], W [Cout, Cin, KH, KW] [, b] [, bn gamma, beta, mean, var] [, residual])
//               -> [N, Ho, Wo, Cout]; attrs stride, pad, act, act_after_residual, bias, bn, eps, residual
//   upsample_add (a [N, H, W, C], b [N, H/f, W/f, C]) -> act(a + upsample(b))     attr act
//   avgpool     (x [N, H, W, C]) -> [N, Ho, Wo, C]  (adaptive)
//   prepend     (prefix [P, C], x [B, T, C]) -> [B, P + T, C]   learned tokens before each sequence
//   rows        (x [B, T, C]) -> [B, count, C]                  attr start
//   add_positional (x [B, T, C]) -> x + pe[offset:offset+T]     attr offset (ACTOR's sinusoids)
//   cross_attention (q [B, Tq, C], kv [B, Tk, 2C]) -> [B, Tq, C]  attr heads
//   positional_queries () -> [B, T, C] = pe[t]
//   temporal_attention (qkv [B*T, N, 3C] [, key_padding [B, T]]) -> [B*T, N, C]  attrs heads, frames
//   token_mean  (x [B, L, C]) -> [B, C]
//   concat_last (a [.., C1], b [.., C2]) -> [.., C1 + C2]
//   gate_mix    (xs, xt [F, N, C], gate [F, 2C]) -> [F, N, C]   MAED's parallel spatial/temporal mix
//   concat_tokens (parts...) -> [B, sum L, C]   parts [B, L, C], [B, H, W, C] or broadcast weights [C] / [P, C]
//   masked_mean (x [B*T, .., C], valid [B, T]) -> [B, C]     attr frames
//   add_video_embeddings (x [B*T, 1 + levels*P, C], level, pos, temp) -> x + embeddings   attr frames
#pragma once
#include "engine/op.h"
#include "kernels/conv2d.h"

namespace kernels {

void register_ops(engine::OpRegistry& registry);
// A registry holding every op above, made once (what most programs pass to an Executor).
const engine::OpRegistry& all_ops();

// The convolution a conv2d node describes (x [N, H, W, Cin], weight [Cout, Cin, KH, KW], attrs
// stride and pad); throws when the shapes do not fit together.
Conv2dShape conv2d_node_shape(const engine::Graph& g, const engine::Node& n);

}  // namespace kernels
