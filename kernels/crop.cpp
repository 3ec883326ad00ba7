// SPDX-License-Identifier: MIT
#include "kernels/crop.h"

#include <cmath>

#include "kernels/launch.h"
#include "kernels/op_adapter.h"
#include "vmp_shaders.h"

namespace kernels {

using engine::BindingKind;

std::vector<float> pack_affines(const std::vector<CropAffine>& crops) {
  std::vector<float> v;
  for (const CropAffine& c : crops) {
    for (float x : c.m) {
      if (!std::isfinite(x)) VMP_FAIL("crop: the affine map is not finite");
      v.push_back(x);
    }
    v.push_back(float(c.frame));
    v.push_back(0.f);
  }
  return v;
}

CropImage::CropImage(engine::Device& d)
    : device_(d),
      pipeline_(elementwise_pipeline(d, shaders::crop_image,
                                     {BindingKind::storage, BindingKind::texel_rgba32f, BindingKind::storage},
                                     sizeof(CropImagePush))) {}

void CropImage::record(engine::Stream& s, const engine::Binding& frames, const engine::Binding& affines,
                       const engine::Binding& out, uint32_t crops, uint32_t frame_count, uint32_t width, uint32_t height,
                       const CropOptions& o) const {
  if (!crops || !frame_count || !width || !height || !o.size) VMP_FAIL("crop: sizes must be positive");
  const uint32_t words = frame_words(width, height);
  require_floats("crop", "frames", frames, uint64_t(frame_count) * words);
  require_floats("crop", "affines", affines, uint64_t(crops) * 8);
  require_floats("crop", "out", out, uint64_t(crops) * o.size * o.size * 4);
  s.dispatch(pipeline_, {frames, affines, out},
             CropImagePush{crops, o.size, width, height, words, frame_count, o.replicate ? 1u : 0u, o.scale, o.offset},
             engine::grid_1d(device_, uint64_t(crops) * o.size * o.size, kLocalSize));
}

// The graph op on this launcher (an engine::OpKernel adapter) and its registration, which
// kernels::register_ops() calls.

namespace {

using namespace adapter;

// crop_image (frames [F, words] (uint8 BGR packed four to a float's bits), affines [N, 8]) ->
// [N, S, S, 3]; attrs width, height (the frames'), replicate (1: border replicated, 0: zero),
// scale, offset (byte / 255 * scale + offset).
class CropImageOp : public engine::OpKernel {
 public:
  CropImageOp(engine::Device& d, const Graph& g, const Node& n) : op_(d) {
    expect_arity(n, 2, 2, 1);
    const TensorDesc &f = in_desc(g, n, 0), &a = in_desc(g, n, 1), &y = out_desc(g, n, 0);
    const double w = n.attrs.number("width", 0), h = n.attrs.number("height", 0);
    if (w < 1 || h < 1 || w > 16384 || h > 16384) VMP_FAIL("width and height must be 1..16384");
    width_ = uint32_t(w), height_ = uint32_t(h);
    if (f.shape.size() != 2 || f.shape[1] != frame_words(width_, height_))
      VMP_FAIL("frames must be [F, " + std::to_string(frame_words(width_, height_)) + "] (width * height * 3 bytes in words)");
    if (y.shape.size() != 4 || y.shape[1] != y.shape[2] || y.shape[3] != 3) VMP_FAIL("output must be [N, S, S, 3]");
    if (a.shape != std::vector<uint32_t>{y.shape[0], 8}) VMP_FAIL("affines must be [N, 8]");
    frames_ = f.shape[0], crops_ = y.shape[0];
    o_.size = y.shape[1];
    o_.replicate = n.attrs.number("replicate", 1) != 0;
    o_.scale = float(n.attrs.number("scale", 1));
    o_.offset = float(n.attrs.number("offset", 0));
  }
  void record(engine::Stream& s, const std::vector<BoundTensor>& in, const std::vector<BoundTensor>& out) const override {
    op_.record(s, in[0].binding, in[1].binding, out[0].binding, crops_, frames_, width_, height_, o_);
  }
  double bytes() const override { return double(crops_) * o_.size * o_.size * (16.0 + 12.0); }

 private:
  CropImage op_;
  CropOptions o_;
  uint32_t width_ = 0, height_ = 0, frames_ = 0, crops_ = 0;
};

}  // namespace

void register_crop_ops(engine::OpRegistry& r) {
  // Each op's attribute keys (numbers, then text): what its constructor reads, nothing else.
  r.add("crop_image", factory<CropImageOp>(), {{"width", "height", "replicate", "scale", "offset"}, {}});
}

}  // namespace kernels
