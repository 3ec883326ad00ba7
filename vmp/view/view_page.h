// SPDX-License-Identifier: MIT
// The viewer page: one self-contained HTML file (three.js inlined, nothing fetched) that plays one
// or more motions on the body, side by side or overlaid, with play/pause, a frame slider, playback
// speed, an orbit camera, the frame number and, given a reference motion, each motion's joint error
// per frame. What `vmp view` and `vmp capture --html` write.
#pragma once
#include <string>
#include <vector>

#include "vmp/body/body_model.h"
#include "vmp/io/motion_clip.h"

namespace vmp {

struct NamedMotion {
  std::string name;  // shown in the legend
  MotionClip motion;
};

struct ViewOptions {
  std::string title = "vmp view";
  bool overlay = false;  // all bodies in one place (default: side by side)
};

// Throws engine::Error, saying how to get one, when this build has no page template (three.js was not
// installed when it was built): commands call it before long work.
void require_view_page();
bool view_page_built();

// The per-frame error the page shows: MPJPE of SMPL's 24 joints, pelvis-aligned, in mm, of `motion`
// against `reference` (brought to the motion's frame rate); frames past the reference's end are NaN.
std::vector<double> per_frame_joint_error(const MotionClip& motion, const MotionClip& reference, const BodyModel& body);

// Writes the page to `path` atomically. `reference` (may be null) is drawn too, in grey, and every
// motion's error is measured against it. Throws engine::Error: no motions, a motion without frames,
// a body without faces, or no page template in this build (with how to get one).
void write_view_page(const std::string& path, const std::vector<NamedMotion>& motions, const NamedMotion* reference,
                     const BodyModel& body, const ViewOptions& options);

}  // namespace vmp
