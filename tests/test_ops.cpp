// SPDX-License-Identifier: MIT
// Every registered graph op, run alone: a one-node graph through the executor (planner, weight
// layouts, descriptor binding, the op's own launchers) against a plain-loop CPU evaluation of the op
// as its adapter documents it (beside its launcher, kernels/<unit>.cpp), in double, on seeded random
// inputs at awkward sizes (1, primes, rows that are not multiples of 4 or of the workgroup). A registered op without a case here fails
// EveryRegisteredOpHasACase, so a new op cannot land untested.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "engine/executor.h"
#include "kernels/ops.h"
#include "tests/kernel_check.h"

namespace {

using engine::Attributes;
using Values = std::vector<std::vector<float>>;  // dense, one per input
using Dense = std::vector<double>;

enum class Fill { uniform, mask, positive };

struct Input {
  std::vector<uint32_t> shape;
  bool weight = false;
  Fill fill = Fill::uniform;
};

struct OpCase {
  std::string op, label;
  std::vector<Input> inputs;
  std::vector<uint32_t> out;
  Attributes attrs;
  std::function<Dense(const Values&)> reference;
};

Attributes numbers(std::map<std::string, double> n, std::map<std::string, std::string> s = {}) {
  Attributes a;
  a.numbers = std::move(n);
  a.strings = std::move(s);
  return a;
}

size_t count(const std::vector<uint32_t>& shape) {
  size_t n = 1;
  for (uint32_t d : shape) n *= d;
  return n;
}

double gelu(double x) { return 0.5 * x * (1 + std::erf(x / std::sqrt(2.0))); }
double activate(double x, const std::string& act, double slope = 0.2, double gain = 1) {
  if (act == "relu") return x > 0 ? x : 0;
  if (act == "gelu") return gelu(x);
  if (act == "leaky") return (x > 0 ? x : slope * x) * gain;
  if (act == "relu6") return x > 0 ? (x < 6 ? x : 6) : 0;
  if (act == "sigmoid") return 1 / (1 + std::exp(-x));
  return x;
}

// ACTOR's sinusoids (kernels/sequence.h): pe[p, 2i] = sin(p / 10000^(2i / C)), pe[p, 2i + 1] = cos.
double positional(uint32_t p, uint32_t c, uint32_t C) {
  const double f = std::exp(-double(c - c % 2) * std::log(10000.0) / C);
  return c % 2 ? std::cos(p * f) : std::sin(p * f);
}

// softmax(q k^T * scale + mask) v for one head; q [Tq, d], k, v [Tk, d] given by accessors.
void attend(uint32_t Tq, uint32_t Tk, uint32_t d, const std::function<double(uint32_t, uint32_t)>& q,
            const std::function<double(uint32_t, uint32_t)>& k, const std::function<double(uint32_t, uint32_t)>& v,
            const std::function<bool(uint32_t)>& ignored, const std::function<double&(uint32_t, uint32_t)>& out) {
  const double scale = 1 / std::sqrt(double(d));
  for (uint32_t i = 0; i < Tq; ++i) {
    std::vector<double> s(Tk, -INFINITY);
    double mx = -INFINITY;
    for (uint32_t j = 0; j < Tk; ++j) {
      if (ignored(j)) continue;
      double dot = 0;
      for (uint32_t c = 0; c < d; ++c) dot += q(i, c) * k(j, c);
      s[j] = dot * scale;
      mx = std::max(mx, s[j]);
    }
    double sum = 0;
    for (uint32_t j = 0; j < Tk; ++j) sum += s[j] == -INFINITY ? 0 : std::exp(s[j] - mx);
    for (uint32_t c = 0; c < d; ++c) {
      double acc = 0;
      for (uint32_t j = 0; j < Tk; ++j)
        if (s[j] != -INFINITY) acc += std::exp(s[j] - mx) / sum * v(j, c);
      out(i, c) = acc;
    }
  }
}

// The cases: each op at least once, most at two awkward shapes.
std::vector<OpCase> cases() {
  std::vector<OpCase> v;

  for (uint32_t rows : {1u, 13u}) {
    v.push_back({"scaled_add", "rows " + std::to_string(rows), {{{rows, 7}}, {{rows, 7}}}, {rows, 7},
                 numbers({{"alpha", 0.5}, {"beta", -2}}), [](const Values& in) {
                   Dense o(in[0].size());
                   for (size_t i = 0; i < o.size(); ++i) o[i] = 0.5 * in[0][i] - 2.0 * in[1][i];
                   return o;
                 }});
  }
  v.push_back({"copy", "[3, 5, 9]", {{{3, 5, 9}}}, {3, 5, 9}, {}, [](const Values& in) {
                 return Dense(in[0].begin(), in[0].end());
               }});
  v.push_back({"scaled_add", "relu6, x 4 + y 4", {{{5, 9}}, {{5, 9}}}, {5, 9},
               numbers({{"alpha", 4}, {"beta", 4}}, {{"act", "relu6"}}), [](const Values& in) {
                 Dense o(in[0].size());
                 for (size_t i = 0; i < o.size(); ++i) o[i] = activate(4.0 * in[0][i] + 4.0 * in[1][i], "relu6");
                 return o;
               }});
  for (const char* act : {"gelu", "relu", "leaky", "relu6", "sigmoid"}) {
    const std::string a = act;
    v.push_back({"activation", a, {{{11, 6}}}, {11, 6}, numbers({{"slope", 0.1}, {"gain", 1.5}}, {{"act", a}}),
                 [a](const Values& in) {
                   Dense o(in[0].size());
                   for (size_t i = 0; i < o.size(); ++i) o[i] = activate(in[0][i], a, 0.1, 1.5);
                   return o;
                 }});
  }
  // linear: a row slice of W (row_start, rows), alpha, a bias, GELU and a residual after it.
  v.push_back({"linear", "x [2, 7, 13], rows 4..11 of W [16, 13], bias, gelu, residual",
               {{{2, 7, 13}}, {{16, 13}, true}, {{16}, true}, {{2, 7, 8}}}, {2, 7, 8},
               numbers({{"row_start", 4}, {"rows", 8}, {"alpha", 0.7}, {"residual", 1}}, {{"act", "gelu"}}),
               [](const Values& in) {
                 Dense o(14 * 8);
                 for (uint32_t r = 0; r < 14; ++r)
                   for (uint32_t j = 0; j < 8; ++j) {
                     double acc = 0;
                     for (uint32_t k = 0; k < 13; ++k) acc += double(in[0][r * 13 + k]) * in[1][(4 + j) * 13 + k];
                     o[r * 8 + j] = gelu(0.7 * acc + in[2][4 + j]) + in[3][r * 8 + j];
                   }
                 return o;
               }});
  v.push_back({"linear", "x [1, 5], W [3, 5], no bias", {{{1, 5}}, {{3, 5}, true}}, {1, 3}, {}, [](const Values& in) {
                 Dense o(3);
                 for (uint32_t j = 0; j < 3; ++j)
                   for (uint32_t k = 0; k < 5; ++k) o[j] += double(in[0][k]) * in[1][j * 5 + k];
                 return o;
               }});
  // layernorm in its four modes.
  auto normalise = [](const float* x, const float* res, uint32_t C, double eps, bool rms, std::vector<double>& y) {
    double mean = 0, var = 0;
    y.assign(C, 0);
    for (uint32_t c = 0; c < C; ++c) y[c] = double(x[c]) + (res ? res[c] : 0);
    if (!rms) {
      for (double t : y) mean += t / C;
    }
    for (double t : y) var += (t - mean) * (t - mean) / C;
    for (double& t : y) t = (t - mean) / std::sqrt(var + eps);
  };
  v.push_back({"layernorm", "affine, residual, 9 rows of 12", {{{9, 12}}, {{12}}, {{12}}, {{9, 12}}}, {9, 12},
               numbers({{"residual", 1}, {"eps", 1e-5}}, {{"mode", "affine"}}), [normalise](const Values& in) {
                 Dense o(9 * 12);
                 std::vector<double> y;
                 for (uint32_t r = 0; r < 9; ++r) {
                   normalise(&in[0][r * 12], &in[3][r * 12], 12, 1e-5, false, y);
                   for (uint32_t c = 0; c < 12; ++c) o[r * 12 + c] = y[c] * in[1][c] + in[2][c];
                 }
                 return o;
               }});
  for (const char* mode : {"plain", "rms"}) {
    const bool rms = mode == std::string("rms");
    v.push_back({"layernorm", mode, {{{5, 8}}}, {5, 8}, numbers({}, {{"mode", mode}}), [normalise, rms](const Values& in) {
                   Dense o(5 * 8);
                   std::vector<double> y;
                   for (uint32_t r = 0; r < 5; ++r) {
                     normalise(&in[0][r * 8], nullptr, 8, rms ? 1e-8 : 1e-5, rms, y);
                     for (uint32_t c = 0; c < 8; ++c) o[r * 8 + c] = y[c];
                   }
                   return o;
                 }});
  }
  v.push_back({"layernorm", "adain, x [3, 7, 8], mod [3, 16]", {{{3, 7, 8}}, {{3, 16}}}, {3, 7, 8},
               numbers({}, {{"mode", "adain"}}), [normalise](const Values& in) {
                 Dense o(3 * 7 * 8);
                 std::vector<double> y;
                 for (uint32_t b = 0; b < 3; ++b)
                   for (uint32_t t = 0; t < 7; ++t) {
                     const uint32_t r = b * 7 + t;
                     normalise(&in[0][r * 8], nullptr, 8, 1e-5, false, y);
                     for (uint32_t c = 0; c < 8; ++c) o[r * 8 + c] = y[c] * (1 + in[1][b * 16 + c]) + in[1][b * 16 + 8 + c];
                   }
                 return o;
               }});
  v.push_back({"layernorm", "adain, x [3, 5, 8], mod [3, 16], residual [3, 1, 8] added to each token",
               {{{3, 5, 8}}, {{3, 16}}, {{3, 1, 8}}}, {3, 5, 8}, numbers({{"residual", 1}}, {{"mode", "adain"}}),
               [normalise](const Values& in) {
                 Dense o(3 * 5 * 8);
                 std::vector<double> y;
                 for (uint32_t b = 0; b < 3; ++b)
                   for (uint32_t t = 0; t < 5; ++t) {
                     const uint32_t r = b * 5 + t;
                     normalise(&in[0][r * 8], &in[2][b * 8], 8, 1e-5, false, y);
                     for (uint32_t c = 0; c < 8; ++c) o[r * 8 + c] = y[c] * (1 + in[1][b * 16 + c]) + in[1][b * 16 + 8 + c];
                   }
                 return o;
               }});
  v.push_back({"softmax", "11 rows of 7, scale 0.5", {{{11, 7}}}, {11, 7}, numbers({{"scale", 0.5}}), [](const Values& in) {
                 Dense o(77);
                 for (uint32_t r = 0; r < 11; ++r) {
                   double mx = -INFINITY, sum = 0;
                   for (uint32_t j = 0; j < 7; ++j) mx = std::max(mx, 0.5 * in[0][r * 7 + j]);
                   for (uint32_t j = 0; j < 7; ++j) sum += std::exp(0.5 * in[0][r * 7 + j] - mx);
                   for (uint32_t j = 0; j < 7; ++j) o[r * 7 + j] = std::exp(0.5 * in[0][r * 7 + j] - mx) / sum;
                 }
                 return o;
               }});
  // attention over packed q | k | v, 3 heads of 4, with a key-padding mask.
  {
    const uint32_t B = 2, T = 5, C = 12, H = 3, d = 4;
    v.push_back({"attention", "B 2, T 5, 3 heads of 4, key padding", {{{B, T, 3 * C}}, {{B, T}, false, Fill::mask}},
                 {B, T, C}, numbers({{"heads", H}}), [=](const Values& in) {
                   Dense o(B * T * C);
                   for (uint32_t b = 0; b < B; ++b)
                     for (uint32_t h = 0; h < H; ++h) {
                       auto at = [&](uint32_t part) {
                         return [&, part](uint32_t t, uint32_t c) { return double(in[0][(b * T + t) * 3 * C + part * C + h * d + c]); };
                       };
                       attend(T, T, d, at(0), at(1), at(2), [&](uint32_t j) { return in[1][b * T + j] > 0.5f; },
                              [&](uint32_t t, uint32_t c) -> double& { return o[(b * T + t) * C + h * d + c]; });
                     }
                   return o;
                 }});
  }
  // conv2d: 3x3 stride 2 with bias, folded batch-norm, ReLU after a residual; and a 1x1 without.
  {
    const uint32_t N = 2, Hh = 7, W = 5, Ci = 3, Co = 6, K = 3, S = 2, P = 1, Ho = 4, Wo = 3;
    v.push_back({"conv2d", "3x3 s2 3->6 @7x5, bias, bn, residual, relu after",
                 {{{N, Hh, W, Ci}},
                  {{Co, Ci, K, K}, true},
                  {{Co}, true},
                  {{Co}, true},
                  {{Co}, true},
                  {{Co}, true},
                  {{Co}, true, Fill::positive},
                  {{N, Ho, Wo, Co}}},
                 {N, Ho, Wo, Co},
                 numbers({{"stride", S}, {"pad", P}, {"bias", 1}, {"bn", 1}, {"residual", 1}, {"act_after_residual", 1}, {"eps", 1e-3}},
                         {{"act", "relu"}}),
                 [=](const Values& in) {
                   Dense o(N * Ho * Wo * Co);
                   for (uint32_t n = 0; n < N; ++n)
                     for (uint32_t y = 0; y < Ho; ++y)
                       for (uint32_t x = 0; x < Wo; ++x)
                         for (uint32_t co = 0; co < Co; ++co) {
                           double acc = 0;
                           for (uint32_t ky = 0; ky < K; ++ky)
                             for (uint32_t kx = 0; kx < K; ++kx) {
                               const int iy = int(y * S + ky) - int(P), ix = int(x * S + kx) - int(P);
                               if (iy < 0 || ix < 0 || iy >= int(Hh) || ix >= int(W)) continue;
                               for (uint32_t ci = 0; ci < Ci; ++ci)
                                 acc += double(in[0][((n * Hh + iy) * W + ix) * Ci + ci]) * in[1][((co * Ci + ci) * K + ky) * K + kx];
                             }
                           acc += in[2][co];
                           const double g = in[3][co] / std::sqrt(double(in[6][co]) + 1e-3);
                           acc = (acc - in[5][co]) * g + in[4][co];
                           const size_t i = ((n * Ho + y) * Wo + x) * Co + co;
                           o[i] = activate(acc + in[7][i], "relu");
                         }
                   return o;
                 }});
    v.push_back({"conv2d", "1x1 5->4 @3x3", {{{1, 3, 3, 5}}, {{4, 5, 1, 1}, true}}, {1, 3, 3, 4}, {}, [](const Values& in) {
                   Dense o(36);
                   for (uint32_t p = 0; p < 9; ++p)
                     for (uint32_t co = 0; co < 4; ++co)
                       for (uint32_t ci = 0; ci < 5; ++ci) o[p * 4 + co] += double(in[0][p * 5 + ci]) * in[1][co * 5 + ci];
                   return o;
                 }});
  }
  // TFLite's padding: SAME at stride 2 pads less before than after; VALID 2x2 down to one pixel.
  // w [Co, Ci, K, K]; pad before, pad_end after, on both axes.
  auto direct_conv = [](uint32_t N, uint32_t H, uint32_t W, uint32_t Ci, uint32_t Co, uint32_t K, uint32_t S,
                        uint32_t P, uint32_t Ho, uint32_t Wo, const std::string& act) {
    return [=](const Values& in) {
      Dense o(size_t(N) * Ho * Wo * Co);
      for (uint32_t n = 0; n < N; ++n)
        for (uint32_t y = 0; y < Ho; ++y)
          for (uint32_t x = 0; x < Wo; ++x)
            for (uint32_t co = 0; co < Co; ++co) {
              double acc = in.size() > 2 ? in[2][co] : 0.0;
              for (uint32_t ky = 0; ky < K; ++ky)
                for (uint32_t kx = 0; kx < K; ++kx) {
                  const int iy = int(y * S + ky) - int(P), ix = int(x * S + kx) - int(P);
                  if (iy < 0 || ix < 0 || iy >= int(H) || ix >= int(W)) continue;
                  for (uint32_t ci = 0; ci < Ci; ++ci)
                    acc += double(in[0][((n * H + iy) * W + ix) * Ci + ci]) * in[1][((co * Ci + ci) * K + ky) * K + kx];
                }
              o[((n * Ho + y) * Wo + x) * Co + co] = activate(acc, act);
            }
      return o;
    };
  };
  v.push_back({"conv2d", "3x3 s2 SAME (pad 0, pad_end 1) 3->5 @8x8, bias, relu6",
               {{{1, 8, 8, 3}}, {{5, 3, 3, 3}, true}, {{5}, true}}, {1, 4, 4, 5},
               numbers({{"stride", 2}, {"pad", 0}, {"pad_end", 1}, {"bias", 1}}, {{"act", "relu6"}}),
               direct_conv(1, 8, 8, 3, 5, 3, 2, 0, 4, 4, "relu6")});
  v.push_back({"conv2d", "2x2 VALID 7->3 @2x2 -> 1x1", {{{2, 2, 2, 7}}, {{3, 7, 2, 2}, true}, {{3}, true}}, {2, 1, 1, 3},
               numbers({{"pad", 0}, {"bias", 1}}), direct_conv(2, 2, 2, 7, 3, 2, 1, 0, 1, 1, "none")});
  // depthwise_conv2d: w [K, K, C]; 3x3 SAME stride 1, and 5x5 stride 2 with TFLite's SAME split.
  auto direct_depthwise = [](uint32_t N, uint32_t H, uint32_t W, uint32_t C, uint32_t K, uint32_t S, uint32_t P,
                             uint32_t Ho, uint32_t Wo, const std::string& act) {
    return [=](const Values& in) {
      Dense o(size_t(N) * Ho * Wo * C);
      for (uint32_t n = 0; n < N; ++n)
        for (uint32_t y = 0; y < Ho; ++y)
          for (uint32_t x = 0; x < Wo; ++x)
            for (uint32_t c = 0; c < C; ++c) {
              double acc = in.size() > 2 ? in[2][c] : 0.0;
              for (uint32_t ky = 0; ky < K; ++ky)
                for (uint32_t kx = 0; kx < K; ++kx) {
                  const int iy = int(y * S + ky) - int(P), ix = int(x * S + kx) - int(P);
                  if (iy < 0 || ix < 0 || iy >= int(H) || ix >= int(W)) continue;
                  acc += double(in[0][((n * H + iy) * W + ix) * C + c]) * in[1][(ky * K + kx) * C + c];
                }
              o[((n * Ho + y) * Wo + x) * C + c] = activate(acc, act);
            }
      return o;
    };
  };
  v.push_back({"depthwise_conv2d", "3x3 s1 SAME C=7 @5x11", {{{2, 5, 11, 7}}, {{3, 3, 7}, true}}, {2, 5, 11, 7},
               numbers({{"pad", 1}}), direct_depthwise(2, 5, 11, 7, 3, 1, 1, 5, 11, "none")});
  v.push_back({"depthwise_conv2d", "5x5 s2 SAME (pad 1, pad_end 2) C=13 @10x10, bias, relu6",
               {{{1, 10, 10, 13}}, {{5, 5, 13}, true}, {{13}, true}}, {1, 5, 5, 13},
               numbers({{"stride", 2}, {"pad", 1}, {"pad_end", 2}, {"bias", 1}}, {{"act", "relu6"}}),
               direct_depthwise(1, 10, 10, 13, 5, 2, 1, 5, 5, "relu6")});
  v.push_back({"maxpool2d", "2x2 s2 C=6 @7x5 (VALID: the last row is left out)", {{{2, 7, 5, 6}}}, {2, 3, 2, 6},
               numbers({{"kernel", 2}, {"stride", 2}}), [](const Values& in) {
                 Dense o(2 * 3 * 2 * 6, -1e300);
                 for (uint32_t n = 0; n < 2; ++n)
                   for (uint32_t y = 0; y < 3; ++y)
                     for (uint32_t x = 0; x < 2; ++x)
                       for (uint32_t c = 0; c < 6; ++c)
                         for (uint32_t ky = 0; ky < 2; ++ky)
                           for (uint32_t kx = 0; kx < 2; ++kx) {
                             double& m = o[((n * 3 + y) * 2 + x) * 6 + c];
                             m = std::max(m, double(in[0][((n * 7 + 2 * y + ky) * 5 + 2 * x + kx) * 6 + c]));
                           }
                 return o;
               }});
  v.push_back({"pad", "[2, 3, 4, 5] rows 1/0, cols 0/2, channels 2/3", {{{2, 3, 4, 5}}}, {2, 4, 6, 10},
               numbers({{"top", 1}, {"right", 2}, {"front", 2}, {"back", 3}}), [](const Values& in) {
                 Dense o(2 * 4 * 6 * 10, 0.0);
                 for (uint32_t n = 0; n < 2; ++n)
                   for (uint32_t y = 0; y < 3; ++y)
                     for (uint32_t x = 0; x < 4; ++x)
                       for (uint32_t c = 0; c < 5; ++c) o[((n * 4 + y + 1) * 6 + x) * 10 + c + 2] = in[0][((n * 3 + y) * 4 + x) * 5 + c];
                 return o;
               }});
  v.push_back({"depth_to_space", "[2, 3, 2, 20] block 2 -> [2, 6, 4, 5]", {{{2, 3, 2, 20}}}, {2, 6, 4, 5},
               numbers({{"block", 2}}), [](const Values& in) {
                 Dense o(2 * 6 * 4 * 5);
                 for (uint32_t n = 0; n < 2; ++n)
                   for (uint32_t y = 0; y < 6; ++y)
                     for (uint32_t x = 0; x < 4; ++x)
                       for (uint32_t c = 0; c < 5; ++c)
                         o[((n * 6 + y) * 4 + x) * 5 + c] = in[0][((n * 3 + y / 2) * 2 + x / 2) * 20 + ((y % 2) * 2 + x % 2) * 5 + c];
                 return o;
               }});
  v.push_back({"reshape", "[3, 7, 2] -> [6, 7] (dense order kept)", {{{3, 7, 2}}}, {6, 7}, {}, [](const Values& in) {
                 return Dense(in[0].begin(), in[0].end());
               }});
  // crop_image: a 5x3 frame's bytes (any bits, read as bytes), two crops by random affines.
  v.push_back({"crop_image", "frame 5x3 -> 2 crops 4x4, border zero, [-1, 1]", {{{1, 12}}, {{2, 8}}}, {2, 4, 4, 3},
               numbers({{"width", 5}, {"height", 3}, {"replicate", 0}, {"scale", 2}, {"offset", -1}}), [](const Values& in) {
                 std::vector<uint8_t> bytes(48);
                 std::memcpy(bytes.data(), in[0].data(), 48);
                 Dense o(2 * 4 * 4 * 3);
                 for (uint32_t n = 0; n < 2; ++n)
                   for (uint32_t row = 0; row < 4; ++row)
                     for (uint32_t u = 0; u < 4; ++u) {
                       const float* m = &in[1][n * 8];
                       // As the shader computes it: float arithmetic, then the bilinear taps.
                       const float x = m[0] * float(u) + m[1] * float(row) + m[2], y = m[3] * float(u) + m[4] * float(row) + m[5];
                       const double fx = std::floor(x), fy = std::floor(y), ax = x - fx, ay = y - fy;
                       auto at = [&](int xx, int yy, int c) -> double {
                         if (xx < 0 || yy < 0 || xx >= 5 || yy >= 3) return 0;
                         return bytes[(size_t(yy) * 5 + size_t(xx)) * 3 + size_t(2 - c)];
                       };
                       for (int c = 0; c < 3; ++c) {
                         const int x0 = int(fx), y0 = int(fy);
                         const double top = at(x0, y0, c) * (1 - ax) + at(x0 + 1, y0, c) * ax;
                         const double bottom = at(x0, y0 + 1, c) * (1 - ax) + at(x0 + 1, y0 + 1, c) * ax;
                         o[((n * 4 + row) * 4 + u) * 3 + size_t(c)] = (top * (1 - ay) + bottom * ay) / 255.0 * 2 - 1;
                       }
                     }
                 return o;
               }});
  v.push_back({"heatmap_keypoints", "[2, 3, 4, 5] maps, beta 3, relative", {{{2, 3, 4, 5}}}, {2, 10},
               numbers({{"beta", 3}, {"relative", 1}}), [](const Values& in) {
                 Dense o(20);
                 for (uint32_t f = 0; f < 2; ++f) {
                   double xy[5][2];
                   for (uint32_t j = 0; j < 5; ++j) {
                     double peak = -1e300, total = 0, x = 0, y = 0;
                     for (uint32_t c = 0; c < 12; ++c) peak = std::max(peak, double(in[0][(f * 12 + c) * 5 + j]));
                     for (uint32_t c = 0; c < 12; ++c) {
                       const double e = std::exp(3 * (in[0][(f * 12 + c) * 5 + j] - peak));
                       total += e, x += e * ((c % 4 + 0.5) / 4 * 2 - 1), y += e * ((c / 4 + 0.5) / 3 * 2 - 1);
                     }
                     xy[j][0] = x / total, xy[j][1] = y / total;
                   }
                   for (uint32_t j = 1; j < 5; ++j)
                     for (uint32_t k = 0; k < 2; ++k) o[f * 10 + 2 * (j - 1) + k] = xy[j][k] - xy[0][k];
                   o[f * 10 + 8] = xy[0][0], o[f * 10 + 9] = xy[0][1];
                 }
                 return o;
               }});
  v.push_back({"upsample_bilinear", "[2, 3, 2, 5] -> [2, 6, 8, 5]", {{{2, 3, 2, 5}}}, {2, 6, 8, 5}, {}, [](const Values& in) {
                 Dense o(2 * 6 * 8 * 5);
                 // PyTorch's align_corners=False source coordinate, clamped at 0 and at the last row / column.
                 auto tap = [](uint32_t dst, uint32_t from, uint32_t to, uint32_t& i0, uint32_t& i1, double& f) {
                   const double src = std::max((dst + 0.5) * from / to - 0.5, 0.0);
                   i0 = std::min(uint32_t(src), from - 1), i1 = std::min(i0 + 1, from - 1), f = src - i0;
                 };
                 for (uint32_t n = 0; n < 2; ++n)
                   for (uint32_t y = 0; y < 6; ++y)
                     for (uint32_t x = 0; x < 8; ++x) {
                       uint32_t y0, y1, x0, x1;
                       double fy, fx;
                       tap(y, 3, 6, y0, y1, fy);
                       tap(x, 2, 8, x0, x1, fx);
                       for (uint32_t c = 0; c < 5; ++c) {
                         auto at = [&](uint32_t yy, uint32_t xx) { return double(in[0][((n * 3 + yy) * 2 + xx) * 5 + c]); };
                         o[((n * 6 + y) * 8 + x) * 5 + c] =
                             (at(y0, x0) * (1 - fx) + at(y0, x1) * fx) * (1 - fy) + (at(y1, x0) * (1 - fx) + at(y1, x1) * fx) * fy;
                       }
                     }
                 return o;
               }});
  v.push_back({"upsample_add", "[2, 6, 4, 5] + 2x [2, 3, 2, 5], relu", {{{2, 6, 4, 5}}, {{2, 3, 2, 5}}}, {2, 6, 4, 5},
               numbers({}, {{"act", "relu"}}), [](const Values& in) {
                 Dense o(2 * 6 * 4 * 5);
                 for (uint32_t n = 0; n < 2; ++n)
                   for (uint32_t y = 0; y < 6; ++y)
                     for (uint32_t x = 0; x < 4; ++x)
                       for (uint32_t c = 0; c < 5; ++c) {
                         const size_t i = ((n * 6 + y) * 4 + x) * 5 + c;
                         o[i] = activate(double(in[0][i]) + in[1][((n * 3 + y / 2) * 2 + x / 2) * 5 + c], "relu");
                       }
                 return o;
               }});
  // Adaptive pooling's bins overlap when the sizes do not divide: PyTorch's floor/ceil bounds.
  v.push_back({"avgpool", "7x5 -> 3x2", {{{2, 7, 5, 6}}}, {2, 3, 2, 6}, {}, [](const Values& in) {
                 Dense o(2 * 3 * 2 * 6);
                 for (uint32_t n = 0; n < 2; ++n)
                   for (uint32_t y = 0; y < 3; ++y)
                     for (uint32_t x = 0; x < 2; ++x) {
                       const uint32_t y0 = y * 7 / 3, y1 = ((y + 1) * 7 + 2) / 3, x0 = x * 5 / 2, x1 = ((x + 1) * 5 + 1) / 2;
                       for (uint32_t c = 0; c < 6; ++c) {
                         double s = 0;
                         for (uint32_t iy = y0; iy < y1; ++iy)
                           for (uint32_t ix = x0; ix < x1; ++ix) s += in[0][((n * 7 + iy) * 5 + ix) * 6 + c];
                         o[((n * 3 + y) * 2 + x) * 6 + c] = s / ((y1 - y0) * (x1 - x0));
                       }
                     }
                 return o;
               }});
  v.push_back({"prepend", "[2, 6] before [3, 5, 6]", {{{2, 6}, true}, {{3, 5, 6}}}, {3, 7, 6}, {}, [](const Values& in) {
                 Dense o(3 * 7 * 6);
                 for (uint32_t b = 0; b < 3; ++b)
                   for (uint32_t t = 0; t < 7; ++t)
                     for (uint32_t c = 0; c < 6; ++c)
                       o[(b * 7 + t) * 6 + c] = t < 2 ? in[0][t * 6 + c] : in[1][(b * 5 + t - 2) * 6 + c];
                 return o;
               }});
  v.push_back({"rows", "tokens 2..4 of [3, 7, 5]", {{{3, 7, 5}}}, {3, 3, 5}, numbers({{"start", 2}}), [](const Values& in) {
                 Dense o(45);
                 for (uint32_t b = 0; b < 3; ++b)
                   for (uint32_t t = 0; t < 3; ++t)
                     for (uint32_t c = 0; c < 5; ++c) o[(b * 3 + t) * 5 + c] = in[0][(b * 7 + 2 + t) * 5 + c];
                 return o;
               }});
  v.push_back({"add_positional", "[2, 5, 8] from offset 3", {{{2, 5, 8}}}, {2, 5, 8}, numbers({{"offset", 3}}), [](const Values& in) {
                 Dense o(80);
                 for (uint32_t b = 0; b < 2; ++b)
                   for (uint32_t t = 0; t < 5; ++t)
                     for (uint32_t c = 0; c < 8; ++c) o[(b * 5 + t) * 8 + c] = in[0][(b * 5 + t) * 8 + c] + positional(3 + t, c, 8);
                 return o;
               }});
  {
    const uint32_t B = 2, Tq = 3, Tk = 7, C = 8, H = 2, d = 4;
    v.push_back({"cross_attention", "q [2, 3, 8], kv [2, 7, 16], 2 heads", {{{B, Tq, C}}, {{B, Tk, 2 * C}}}, {B, Tq, C},
                 numbers({{"heads", H}}), [=](const Values& in) {
                   Dense o(B * Tq * C);
                   for (uint32_t b = 0; b < B; ++b)
                     for (uint32_t h = 0; h < H; ++h)
                       attend(Tq, Tk, d, [&](uint32_t t, uint32_t c) { return double(in[0][(b * Tq + t) * C + h * d + c]); },
                              [&](uint32_t t, uint32_t c) { return double(in[1][(b * Tk + t) * 2 * C + h * d + c]); },
                              [&](uint32_t t, uint32_t c) { return double(in[1][(b * Tk + t) * 2 * C + C + h * d + c]); },
                              [](uint32_t) { return false; },
                              [&](uint32_t t, uint32_t c) -> double& { return o[(b * Tq + t) * C + h * d + c]; });
                   return o;
                 }});
  }
  v.push_back({"positional_queries", "[3, 5, 12]", {}, {3, 5, 12}, {}, [](const Values&) {
                 Dense o(180);
                 for (uint32_t b = 0; b < 3; ++b)
                   for (uint32_t t = 0; t < 5; ++t)
                     for (uint32_t c = 0; c < 12; ++c) o[(b * 5 + t) * 12 + c] = positional(t, c, 12);
                 return o;
               }});
  {
    const uint32_t B = 2, T = 3, N = 5, C = 8, H = 2, d = 4;
    v.push_back({"temporal_attention", "2 clips of 3 frames, 5 tokens, 2 heads, key padding",
                 {{{B * T, N, 3 * C}}, {{B, T}, false, Fill::mask}}, {B * T, N, C}, numbers({{"heads", H}, {"frames", T}}),
                 [=](const Values& in) {
                   Dense o(B * T * N * C);
                   for (uint32_t b = 0; b < B; ++b)
                     for (uint32_t n = 0; n < N; ++n)
                       for (uint32_t h = 0; h < H; ++h) {
                         auto at = [&](uint32_t part) {
                           return [&, part](uint32_t t, uint32_t c) {
                             return double(in[0][((b * T + t) * N + n) * 3 * C + part * C + h * d + c]);
                           };
                         };
                         attend(T, T, d, at(0), at(1), at(2), [&](uint32_t j) { return in[1][b * T + j] > 0.5f; },
                                [&](uint32_t t, uint32_t c) -> double& { return o[((b * T + t) * N + n) * C + h * d + c]; });
                       }
                   return o;
                 }});
  }
  v.push_back({"token_mean", "[3, 7, 8]", {{{3, 7, 8}}}, {3, 8}, {}, [](const Values& in) {
                 Dense o(24);
                 for (uint32_t b = 0; b < 3; ++b)
                   for (uint32_t t = 0; t < 7; ++t)
                     for (uint32_t c = 0; c < 8; ++c) o[b * 8 + c] += in[0][(b * 7 + t) * 8 + c] / 7.0;
                 return o;
               }});
  v.push_back({"concat_last", "[5, 4] | [5, 8]", {{{5, 4}}, {{5, 8}}}, {5, 12}, {}, [](const Values& in) {
                 Dense o(60);
                 for (uint32_t r = 0; r < 5; ++r)
                   for (uint32_t c = 0; c < 12; ++c) o[r * 12 + c] = c < 4 ? in[0][r * 4 + c] : in[1][r * 8 + c - 4];
                 return o;
               }});
  v.push_back({"gate_mix", "F 3, N 5, C 8", {{{3, 5, 8}}, {{3, 5, 8}}, {{3, 16}}}, {3, 5, 8}, {}, [](const Values& in) {
                 Dense o(120);
                 for (uint32_t f = 0; f < 3; ++f)
                   for (uint32_t c = 0; c < 8; ++c) {
                     const double g0 = in[2][f * 16 + 2 * c], g1 = in[2][f * 16 + 2 * c + 1], m = std::max(g0, g1);
                     const double a0 = std::exp(g0 - m) / (std::exp(g0 - m) + std::exp(g1 - m)), a1 = 1 - a0;
                     for (uint32_t n = 0; n < 5; ++n) {
                       const size_t i = (f * 5 + n) * 8 + c;
                       o[i] = in[0][i] * a0 + in[1][i] * a1;
                     }
                   }
                 return o;
               }});
  // A broadcast weight [C], a grid [B, H, W, C] and a sequence [B, L, C], in that order.
  v.push_back({"concat_tokens", "cls [4], grid [2, 2, 3, 4], tokens [2, 5, 4]",
               {{{4}, true}, {{2, 2, 3, 4}}, {{2, 5, 4}}}, {2, 12, 4}, {}, [](const Values& in) {
                 Dense o(2 * 12 * 4);
                 for (uint32_t b = 0; b < 2; ++b)
                   for (uint32_t t = 0; t < 12; ++t)
                     for (uint32_t c = 0; c < 4; ++c)
                       o[(b * 12 + t) * 4 + c] = t == 0 ? in[0][c] : t < 7 ? in[1][(b * 6 + t - 1) * 4 + c] : in[2][(b * 5 + t - 7) * 4 + c];
                 return o;
               }});
  // The person detector's scores: [1, L, 1] parts (rows of one channel, padded to 4).
  v.push_back({"concat_tokens", "scores [1, 7, 1] + [1, 3, 1]", {{{1, 7, 1}}, {{1, 3, 1}}}, {1, 10, 1}, {},
               [](const Values& in) {
                 Dense o(10);
                 for (uint32_t t = 0; t < 10; ++t) o[t] = t < 7 ? in[0][t] : in[1][t - 7];
                 return o;
               }});
  v.push_back({"masked_mean", "B 3 of T 4 frames, C 8", {{{12, 8}}, {{3, 4}, false, Fill::mask}}, {3, 8},
               numbers({{"frames", 4}}), [](const Values& in) {
                 Dense o(24);
                 for (uint32_t b = 0; b < 3; ++b) {
                   double valid = 0;
                   for (uint32_t t = 0; t < 4; ++t) valid += in[1][b * 4 + t] > 0.5f;
                   for (uint32_t t = 0; t < 4; ++t)
                     if (in[1][b * 4 + t] > 0.5f)
                       for (uint32_t c = 0; c < 8; ++c) o[b * 8 + c] += in[0][(b * 4 + t) * 8 + c] / valid;
                 }
                 return o;
               }});
  {
    const uint32_t B = 2, T = 3, levels = 2, P = 3, C = 4, L = 1 + levels * P;
    v.push_back({"add_video_embeddings", "2 clips of 3 frames, 2 levels of 3 tokens",
                 {{{B * T, L, C}}, {{levels, C}, true}, {{P, C}, true}, {{5, C}, true}}, {B * T, L, C},
                 numbers({{"frames", T}}), [=](const Values& in) {
                   Dense o(B * T * L * C);
                   for (uint32_t f = 0; f < B * T; ++f)
                     for (uint32_t k = 0; k < L; ++k)
                       for (uint32_t c = 0; c < C; ++c) {
                         double e = in[3][(f % T) * C + c];
                         if (k > 0) e += double(in[1][((k - 1) / P) * C + c]) + in[2][((k - 1) % P) * C + c];
                         o[(f * L + k) * C + c] = in[0][(f * L + k) * C + c] + e;
                       }
                   return o;
                 }});
  }
  return v;
}

std::vector<float> fill(const Input& in, uint32_t seed) {
  std::vector<float> x = vmp_test::random_uniform(count(in.shape), seed);
  if (in.fill == Fill::positive)
    for (float& t : x) t = 0.5f + std::fabs(t);
  if (in.fill == Fill::mask) {
    // 0/1 values whose every row has both: a key-padding mask (1 = ignore) keeps a key, a valid mask
    // (1 = real) has a frame.
    const uint32_t row = in.shape.back();
    for (size_t i = 0; i < x.size(); ++i) x[i] = i % row == 0 ? 0.f : i % row == row - 1 ? 1.f : (x[i] > 0 ? 1.f : 0.f);
  }
  return x;
}

class OpsTest : public vmp_test::DeviceTest {};

TEST_F(OpsTest, EveryOpAloneMatchesItsCpuEvaluation) {
  uint32_t seed = 100;
  for (const OpCase& c : cases()) {
    SCOPED_TRACE(c.op + ": " + c.label);
    engine::Graph g;
    std::vector<engine::TensorId> ids;
    std::map<std::string, std::vector<float>> weights;
    Values values;
    for (size_t i = 0; i < c.inputs.size(); ++i) {
      const std::string name = "in" + std::to_string(i);
      values.push_back(fill(c.inputs[i], seed++));
      ids.push_back(c.inputs[i].weight ? g.weight(name, c.inputs[i].shape) : g.input(name, c.inputs[i].shape));
      if (c.inputs[i].weight) weights[name] = values.back();
    }
    const engine::TensorId out = g.tensor("out", c.out);
    g.add(c.op, ids, {out}, c.attrs, "node");
    g.mark_output(out);
    engine::Executor ex(dev(), g, vmp_test::ops(), [&](const engine::TensorDesc& d) { return weights.at(d.name); });
    for (size_t i = 0; i < c.inputs.size(); ++i)
      if (!c.inputs[i].weight) ex.set_input("in" + std::to_string(i), values[i]);
    ex.run();
    const Dense want = c.reference(values);
    ASSERT_EQ(want.size(), count(c.out));
    vmp_test::Tol tol;
    tol.abs = tol.rel = 1e-4;
    EXPECT_TRUE(vmp_test::compare(ex.output("out"), std::vector<float>(want.begin(), want.end()), tol, c.op + " " + c.label));
  }
}

TEST(Ops, EveryRegisteredOpHasACase) {
  std::set<std::string> covered;
  for (const OpCase& c : cases()) covered.insert(c.op);
  for (const std::string& op : vmp_test::ops().names()) EXPECT_TRUE(covered.count(op)) << op << " has no case in test_ops";
  for (const std::string& op : covered) EXPECT_TRUE(vmp_test::ops().has(op)) << op << " is not registered";
}

}  // namespace
