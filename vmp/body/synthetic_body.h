// SPDX-License-Identifier: MIT
// A synthetic stand-in for SMPL with exactly its array shapes (6890 vertices, 13776 faces, 24 joints
// in SMPL's tree, 10 shape directions, 207 pose correctives), so that every buffer size matches the
// real model, which is licensed and never shipped. It is generated, deterministically, in well under a
// second; nothing is committed as a binary.
//
// The body is one closed tube (genus 0, so V - E + F = 2 holds with SMPL's counts) swept along a
// depth-first tour of the skeleton in SMPL's rest pose (T-pose, about 1.72 m, y up, +x = the body's
// left, +z = forward): each limb is walked out and back, the radius follows the limb, the ends are
// rounded. A ring of the tube sits exactly on every joint, and J_regressor averages that ring, so the
// regressed rest joints are the skeleton's joints. Skinning weights fall off smoothly with the distance
// to each bone; the 10 shape directions mean: height, girth, arm length, leg length, shoulder width,
// belly, then four small smooth fields; the pose correctives are small and smooth.
#pragma once
#include <vector>

#include "vmp/body/body_model.h"

namespace vmp {

struct SyntheticBody {
  BodyModel model;
  std::vector<float> J_regressor_lsp14;  // [14, V]: LSP order (R ankle, R knee, R hip, L hip, L knee,
                                         // L ankle, R wrist, R elbow, R shoulder, L shoulder, L elbow,
                                         // L wrist, neck, head top)
  std::vector<float> rest_joints;        // [24, 3], the skeleton it was built on
};

SyntheticBody make_synthetic_body();

// Writes an SMPL-format safetensors file (the arrays load_body_model reads, plus J_regressor_lsp14).
void write_body_model(const std::string& path, const SyntheticBody& body);

}  // namespace vmp
