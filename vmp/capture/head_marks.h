// SPDX-License-Identifier: MIT
// A face on the body's head for the synthetic views: eyes, brows and a mouth on its front, so that the
// front of a head differs from its back as a person's does. BlazePose (trained on people) otherwise
// meets a blank ball, takes the back of the head for a face half the time and swaps the body's left
// and right. The marks sit where body_landmarks.py puts BlazePose's face points (eyes 0.10 m above
// the head joint and 0.033 m to each side, the mouth 0.03 m above it), found on any body's rest mesh
// by casting rays at the front of its head, and ride on the mesh's faces as it is posed.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "vmp/body/body_model.h"
#include "vmp/capture/render.h"

namespace vmp {

// A point on a mesh face: (1 - u - v) a + u b + v c of the face's corners.
struct MarkAnchor {
  uint32_t face = 0;
  float u = 0, v = 0;
};

struct HeadMarks {
  struct Mark {
    std::vector<MarkAnchor> outline;
    uint8_t part = 0;  // the clothing part whose colour it takes (kEyesPart, kLipsPart)
  };
  std::vector<Mark> marks;
  std::vector<uint8_t> head_faces;      // 1 for the faces marks may be drawn on (render_mesh's mark_surface)
  std::vector<uint32_t> head_vertices;  // their corners, whose centre gives the marks' outward direction
};

// The head is the faces whose first corner the head joint (15) skins most. Throws when the body has
// no faces or its head none.
HeadMarks head_marks(const BodyModel& body);

// The marks on a posed mesh (verts [V, 3], the frame render_mesh draws), for RenderOptions::marks.
std::vector<RenderMark> place_head_marks(const HeadMarks& marks, const float* verts, const std::vector<uint32_t>& faces);

}  // namespace vmp
