// SPDX-License-Identifier: MIT
// Domain randomisation for the synthetic training views (`vmp synth`): what a view looks like and
// where its camera is, drawn from a seeded generator so that the video encoder cannot learn one
// picture. Everything is fixed over the frames of a view (one still camera, one scene), as in a
// real clip; the crop follows the person, so the background slides behind them.
#pragma once
#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "vmp/body/body_model.h"

namespace vmp {

// The body's faces by what would cover them: 0 skin (face, neck, forearms, hands), 1 top (torso,
// collars, upper arms), 2 bottoms (hips, legs), 3 shoes (feet), from the joint that skins the most
// of each face's first vertex; 4 hair, the head's faces behind and above the face (by their rest
// position about the head joint). Parts 5 and 6 colour the face's marks (vmp/capture/head_marks.h).
std::vector<uint8_t> clothing_parts(const BodyModel& body);
constexpr uint8_t kHairPart = 4, kEyesPart = 5, kLipsPart = 6;
constexpr size_t kClothingParts = 7;

struct Occluder {
  bool ellipse = false;
  float cx = 0, cy = 0, w = 0, h = 0, angle_deg = 0;  // in crop fractions [0, 1] (centre, size)
  std::array<uint8_t, 3> colour{};
  bool textured = false;  // filled with a patch of noise rather than the plain colour
};

struct SceneLook {
  int size = 0;                     // the crop side the look is for
  std::vector<uint8_t> background;  // [2 size, 2 size, 3] BGR; a view shows a size x size window of it
  std::array<std::array<float, 3>, kClothingParts> colours{};  // per clothing part, BGR per unit of shade
  std::array<float, 3> colour_floor{};
  std::array<float, 3> light{};  // towards the light, view frame
  float ambient = 0.25f;
  std::vector<Occluder> occluders;  // drawn over the person
  float sensor_noise = 0;           // std of the per-pixel noise added last (0-255 scale)
  const char* background_kind = "plain";  // plain, gradient, noise, stripes, checker, blobs
};

struct SceneCamera {
  float yaw_deg = 0, pitch_deg = 0, roll_deg = 0;  // pitch > 0: the camera above, looking down
  float view_height_m = 2.2f;                       // metres across the crop at the pelvis
  float camera_distance_m = 0;                      // 0: orthographic
  float offset_x_m = 0, offset_y_m = 0;             // the crop's centre off the pelvis (box jitter), view frame
};

SceneLook random_look(std::mt19937_64& rng, int size);
SceneCamera random_camera(std::mt19937_64& rng);
// SMPL shape coefficients ~ N(0, 1), clipped to +-2.5.
std::vector<float> random_betas(std::mt19937_64& rng, size_t count = 10);

// The size x size window of the look's background whose top-left corner is (x0, y0) in it (clamped).
std::vector<uint8_t> background_window(const SceneLook& look, int x0, int y0);
// The look's occluders and sensor noise over a rendered size x size BGR picture; `frame_seed` varies
// the noise between frames.
void finish_picture(std::vector<uint8_t>& bgr, const SceneLook& look, uint64_t frame_seed);

}  // namespace vmp
