// SPDX-License-Identifier: MIT
// Motions as the tools read and write them: SMPL parameters per frame (AMASS-style .npz: poses as
// axis-angle, trans, betas, mocap_framerate, gender), read from .npz or from a CMU-skeleton BVH
// (retargeted onto a body's rest skeleton), resampled in time, and converted to and from the model's
// 157 features per frame ([translation | 24 x 6D rotation | 10 betas], docs/MODEL.md D2).
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "vmp/body/body_model.h"
#include "vmp/io/bvh.h"
#include "vmp/io/motion_clip.h"

namespace vmp {

constexpr uint32_t kMotionFeatures = 157;

// The body's rest joints for a shape, J_regressor . (v_template + shapedirs . betas): [24 * 3]
// (betas may be shorter than the body's shape space, or empty: the mean shape).
std::vector<float> rest_joints_of(const BodyModel& body, const std::vector<float>& betas = {});
// The body's rest vertices for a shape, v_template + shapedirs . betas: [V * 3].
std::vector<double> shaped_vertices(const BodyModel& body, const std::vector<float>& betas = {});

// By extension: .npz (AMASS-style; poses [T, 72], or SMPL-H / SMPL-X [T, 156 / 165] whose first 22
// joints are SMPL's, the two hand joints then set to rest) or .bvh (any rig of vmp/motion/rigs.h,
// recognised by its joint names, or the given `rig`: its joints mapped onto SMPL's 24, in metres, and
// retargeted onto `body` as vmp/motion/retarget.h documents). Throws engine::Error naming the file:
// unreadable, an unknown extension, missing or mis-shaped arrays, no frames, NaN, a rig it cannot map.
struct RigMap;
MotionClip load_motion(const std::string& path, const BodyModel& body, const RigMap* rig = nullptr);
MotionClip motion_from_bvh(const BvhMotion& bvh, const BodyModel& body, const std::string& what,
                           const RigMap* rig = nullptr);

// Writes an AMASS-style .npz (atomically): poses [T, 72], trans [T, 3], betas [10], mocap_framerate,
// gender.
// per_frame: more arrays of one value per frame (rectify's prior_residual_deg), written beside them.
void save_motion_npz(const std::string& path, const MotionClip& m,
                     const std::map<std::string, std::vector<float>>& per_frame = {});

// The motion at another frame rate, by linear interpolation of translations and 6D rotations
// (re-orthonormalised). frames: how many to make (frames past the end repeat the last one); 0: as many
// as fit in the clip's duration.
MotionClip resample(const MotionClip& m, double fps, uint32_t frames = 0);

// Features [count, 157] of frames [first, first + count), translation relative to frame `first`.
std::vector<float> motion_features(const MotionClip& m, uint32_t first, uint32_t count);
// The same with the translation the body layer poses with: the motion's own (absolute), or zero.
std::vector<float> posing_features(const MotionClip& m, uint32_t first, uint32_t count, bool with_translation);
// The heading of features' first frame: the turn about the vertical (radians) of the body's forward
// axis (+z at rest) from +z. turn_features turns every frame's root rotation and translation by
// `yaw` about the vertical (through the origin); clips go through the prior at canonical heading,
// turn_features(f, -canonical_heading(f)), as vmp/reference/train_prior.py trains it.
double canonical_heading(const std::vector<float>& features);
void turn_features(std::vector<float>& features, uint32_t frames, double yaw);
// Every one of `frames` rows of features [.., 157] turned by the rotation R (row-major 3x3, through
// the origin): the root's rotation becomes R times it (its 6D made a rotation first), the translation
// R times it; the joints' own rotations and the betas stay.
void rotate_features(float* features, uint32_t frames, const float R[9]);
// SMPL's joint that is `j`'s mirror image (left <-> right; the spine, neck, head and pelvis are their own).
uint32_t mirror_smpl_joint(uint32_t j);
// Every one of `frames` rows of features [.., 157] as a mirror that flips x (through the origin) shows
// the motion: left and right joints swapped, every rotation R made F R F with F = diag(-1, 1, 1), the
// translation's x negated; the betas stay (the body is taken as symmetric). Twice gives the rows back.
// vmp/reference/train_prior.py mirrored_motion.
void mirror_features(float* features, uint32_t frames);
// Back from features [frames, 157] (translations taken as they are; betas: the frames' mean).
MotionClip motion_from_features(const std::vector<float>& features, uint32_t frames, double fps);

}  // namespace vmp
