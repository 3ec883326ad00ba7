// SPDX-License-Identifier: MIT
// The SMPL body layer on the device (docs/MODEL.md §1): per frame, 24 joint rotations (6D or
// axis-angle), shape coefficients and a root translation in; posed joints and the skinned mesh out.
// Shape blend, rest joints and pose blend are Linear layers (GEMM); the rest joints use
// J_regressor . (v_template + shapedirs . beta), precomputed as one small Linear over beta at load.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "engine/device.h"
#include "engine/stream.h"
#include "kernels/gemm.h"
#include "kernels/rotation.h"
#include "kernels/smpl_arrays.h"

namespace kernels {

struct SmplFkPush {
  uint32_t frames, ldj, ldf;
};
struct SmplSkinPush {
  uint32_t frames, V, ldv;
};
struct SmplRegressPush {
  uint32_t frames, E, V;
};

class SmplLayer {
 public:
  // extra_regressor: optional [E, V] (e.g. 14 LSP joints), applied to the skinned vertices.
  SmplLayer(engine::Device& device, const Gemm& gemm, const SmplArrays& body, uint32_t max_frames,
            const std::vector<float>& extra_regressor = {});
  // rotations: [frames, 24, 6] (6D) or [frames, 24, 3] (axis-angle); betas [frames, round_up4(S)];
  // trans [frames, 3]. Records all stages with their barriers; outputs stay in the layer's buffers.
  void record(engine::Stream& s, uint32_t frames, RotationInput kind, const engine::Binding& rotations,
              const engine::Binding& betas, const engine::Binding& trans) const;
  const engine::Buffer& vertices() const { return *verts_; }  // [frames, V, 3]
  const engine::Buffer& joints() const { return *joints_; }   // [frames, 24, 3]
  const engine::Buffer* extra_joints() const { return extra_.get(); }  // [frames, E, 3], if a regressor was given
  uint32_t extra_joint_count() const { return E_; }
  uint32_t vertex_count() const { return V_; }
  uint32_t max_frames() const { return max_frames_; }
  double bytes(uint32_t frames) const;  // what a pass reads and writes, for GB/s figures

 private:
  engine::Device& device_;
  uint32_t V_, S_, max_frames_, E_ = 0;
  RotationToMatrix rot_;
  std::unique_ptr<Linear> shape_, joints_rest_, pose_;
  const engine::Pipeline& fk_;
  const engine::Pipeline& skin_;
  const engine::Pipeline& regress_;
  std::unique_ptr<engine::Buffer> parents_, weights_, R_, v_shaped_, J_rest_, feat_, A_, chain_, v_posed_, verts_,
      joints_, regressor_, extra_;
};

// Reference in double: verts [frames, V, 3], joints [frames, 24, 3] from rotation matrices
// [frames, 24, 9], betas [frames, S] and trans [frames, 3].
void smpl_ref(const SmplArrays& body, uint32_t frames, const float* rotmats, const float* betas, const float* trans,
              float* verts, float* joints);

}  // namespace kernels
