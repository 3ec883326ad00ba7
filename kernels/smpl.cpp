// SPDX-License-Identifier: MIT
#include "kernels/smpl.h"

#include "kernels/launch.h"
#include "vmp_shaders.h"

namespace kernels {

using engine::BindingKind;
using engine::Buffer;
using engine::MemoryKind;

namespace {
std::unique_ptr<Buffer> make(engine::Device& d, size_t floats, const char* label) {
  return std::make_unique<Buffer>(d, std::max<size_t>(floats, 4) * 4, MemoryKind::device, label);
}
}  // namespace

SmplLayer::SmplLayer(engine::Device& d, const Gemm& gemm, const SmplArrays& b, uint32_t max_frames,
                     const std::vector<float>& extra_regressor)
    : device_(d),
      V_(b.V),
      S_(b.S),
      max_frames_(max_frames),
      rot_(d),
      fk_(elementwise_pipeline(d, shaders::smpl_fk,
                               {BindingKind::storage, BindingKind::storage, BindingKind::storage, BindingKind::storage,
                                BindingKind::storage, BindingKind::storage, BindingKind::storage, BindingKind::storage},
                               sizeof(SmplFkPush))),
      skin_(elementwise_pipeline(d, shaders::smpl_skin,
                                 {BindingKind::storage, BindingKind::texel_rgba32f, BindingKind::texel_rgba32f,
                                  BindingKind::storage, BindingKind::storage},
                                 sizeof(SmplSkinPush))),
      regress_(elementwise_pipeline(d, shaders::smpl_regress,
                                    {BindingKind::storage, BindingKind::storage, BindingKind::storage},
                                    sizeof(SmplRegressPush))) {
  const uint32_t V = b.V, S = b.S, J = kSmplJoints;
  if (V == 0 || S == 0 || max_frames == 0) VMP_FAIL("smpl: empty body model or batch");
  if (b.v_template.size() != size_t(V) * 3 || b.shapedirs.size() != size_t(V) * 3 * S ||
      b.posedirs.size() != size_t(V) * 3 * 207 || b.J_regressor.size() != size_t(J) * V ||
      b.weights.size() != size_t(V) * J || b.parents.size() != J)
    VMP_FAIL("smpl: body arrays do not have SMPL's shapes");
  for (uint32_t i = 1; i < J; ++i)
    if (b.parents[i] < 0 || b.parents[i] >= int32_t(i)) VMP_FAIL("smpl: parents must satisfy parents[i] < i");
  // Rest joints are linear in beta: J = (J_reg . v_template) + (J_reg . shapedirs) . beta.
  std::vector<double> jw(size_t(3 * J) * S, 0.0), jb(3 * J, 0.0);
  for (uint32_t j = 0; j < J; ++j)
    for (uint32_t v = 0; v < V; ++v) {
      const double r = b.J_regressor[size_t(j) * V + v];
      if (r == 0) continue;
      for (uint32_t k = 0; k < 3; ++k) {
        jb[3 * j + k] += r * b.v_template[3 * size_t(v) + k];
        for (uint32_t l = 0; l < S; ++l) jw[(3 * j + k) * S + l] += r * b.shapedirs[(3 * size_t(v) + k) * S + l];
      }
    }
  const std::vector<float> jwf(jw.begin(), jw.end()), jbf(jb.begin(), jb.end());
  shape_ = std::make_unique<Linear>(d, gemm, S, 3 * V, b.shapedirs.data(), b.v_template.data());
  joints_rest_ = std::make_unique<Linear>(d, gemm, S, 3 * J, jwf.data(), jbf.data());
  pose_ = std::make_unique<Linear>(d, gemm, 207, 3 * V, b.posedirs.data(), nullptr);

  std::vector<uint32_t> parents(J);
  for (uint32_t i = 0; i < J; ++i) parents[i] = b.parents[i] < 0 ? 0xFFFFFFFFu : uint32_t(b.parents[i]);
  parents_ = make(d, J, "smpl parents");
  d.upload(*parents_, 0, parents.data(), J * 4);
  weights_ = make(d, size_t(V) * J, "smpl weights");
  d.upload(*weights_, 0, b.weights.data(), b.weights.size() * 4);
  const size_t F = max_frames, ldv = round_up4(3 * V);
  R_ = make(d, F * J * 9, "smpl rotations");
  v_shaped_ = make(d, F * ldv, "smpl v_shaped");
  J_rest_ = make(d, F * 3 * J, "smpl rest joints");
  feat_ = make(d, F * round_up4(207), "smpl pose feature");
  A_ = make(d, F * J * 12, "smpl transforms");
  chain_ = make(d, F * J * 12, "smpl chain");
  v_posed_ = make(d, F * ldv, "smpl v_posed");
  verts_ = make(d, F * V * 3, "smpl vertices");
  joints_ = make(d, F * J * 3, "smpl joints");
  if (!extra_regressor.empty()) {
    if (extra_regressor.size() % V) VMP_FAIL("smpl: the extra regressor must be [E, V]");
    E_ = static_cast<uint32_t>(extra_regressor.size() / V);
    regressor_ = make(d, extra_regressor.size(), "smpl extra regressor");
    d.upload(*regressor_, 0, extra_regressor.data(), extra_regressor.size() * 4);
    extra_ = make(d, F * E_ * 3, "smpl extra joints");
  }
}

void SmplLayer::record(engine::Stream& s, uint32_t frames, RotationInput kind, const engine::Binding& rotations,
                       const engine::Binding& betas, const engine::Binding& trans) const {
  if (frames == 0 || frames > max_frames_)
    VMP_FAIL("smpl: " + std::to_string(frames) + " frames, the layer was built for at most " + std::to_string(max_frames_));
  const uint32_t J = kSmplJoints, ldv = round_up4(3 * V_);
  require_floats("smpl", "trans", trans, uint64_t(frames) * 3);
  rot_.record(s, kind, rotations, R_->all(), frames * J);
  shape_->record(s, frames, betas, v_shaped_->all());
  joints_rest_->record(s, frames, betas, J_rest_->all());
  s.barrier();
  s.dispatch(fk_, {R_->all(), J_rest_->all(), parents_->all(), trans, joints_->all(), A_->all(), feat_->all(), chain_->all()},
             SmplFkPush{frames, 3 * J, round_up4(207)}, engine::grid_1d(device_, frames, kLocalSize));
  s.barrier();
  const engine::Binding shaped = v_shaped_->all();
  pose_->record(s, frames, feat_->all(), v_posed_->all(), {}, &shaped);
  s.barrier();
  s.dispatch(skin_, {v_posed_->all(), weights_->all(), A_->all(), trans, verts_->all()}, SmplSkinPush{frames, V_, ldv},
             engine::grid_1d(device_, uint64_t(frames) * V_, kLocalSize));
  if (E_) {
    s.barrier();
    s.dispatch(regress_, {regressor_->all(), verts_->all(), extra_->all()}, SmplRegressPush{frames, E_, V_},
               engine::grid_1d(device_, uint64_t(frames) * E_ * 3, kLocalSize));
  }
}

double SmplLayer::bytes(uint32_t frames) const {
  // posedirs and shapedirs streamed once per pass, weights once, per-frame vectors in and out.
  const double per_frame = 4.0 * (3.0 * V_) * 5;  // v_shaped, v_posed (x2), verts
  return 4.0 * (3.0 * V_ * (207 + S_) + V_ * 24.0) + frames * per_frame;
}

}  // namespace kernels
