// SPDX-License-Identifier: MIT
// A motion as glTF 2.0 binary (.glb), for three.js, Blender and game engines: the body's mesh in its
// rest shape (the motion's betas) skinned to the 24-joint SMPL skeleton, and the motion as one
// animation (each joint's rotation and the root's translation per frame, at the motion's rate,
// linear interpolation). glTF is y-up, metres, like SMPL. Linear blend skinning only: SMPL's pose
// corrective blend shapes are not in the file, so elbows and knees fold a little more than vmp's own
// body layer draws them; the joints are exactly where it puts them.
#pragma once
#include <string>

#include "vmp/body/body_model.h"
#include "vmp/io/motion_clip.h"

namespace vmp {

// Writes `path` atomically. Throws engine::Error when the motion has no frames or the body no faces.
void write_gltf(const std::string& path, const MotionClip& motion, const BodyModel& body);

}  // namespace vmp
