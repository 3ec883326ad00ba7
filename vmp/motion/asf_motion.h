// SPDX-License-Identifier: MIT
// ASF/AMC motions (vmp/io/asf_amc.h) onto SMPL: the skeleton and motion as a BvhMotion (a joint at
// the start of each bone, rotating as Acclaim's forward kinematics does, M = M_parent C R C^-1), then
// the rig "cmu-asf-amc" of vmp/motion/rigs.h in the skeleton's own length unit.
#pragma once
#include <string>

#include "vmp/body/body_model.h"
#include "vmp/io/asf_amc.h"
#include "vmp/io/bvh.h"
#include "vmp/io/motion_clip.h"

namespace vmp {

// Joint "root" (the AMC's translation, in the file's units, and rotation), then one joint per bone
// named as the bone, where the bone starts (its parent's end), with End Sites at the leaves' ends.
// The AMC has no frame rate: `fps` gives it (CMU captured at 120).
BvhMotion bvh_from_asf_amc(const AsfSkeleton& skeleton, const AmcMotion& motion, double fps);

// Reads both files and retargets onto `body` (throws engine::Error naming the file).
MotionClip motion_from_asf_amc(const std::string& asf_path, const std::string& amc_path, const BodyModel& body,
                               double fps = 120);

// The .asf for an .amc given without one: SS.asf for SS_TT.amc beside it, else the folder's only .asf.
// Throws engine::Error saying how to give it when there is none or several.
std::string asf_beside(const std::string& amc_path);

}  // namespace vmp
