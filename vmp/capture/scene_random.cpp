// SPDX-License-Identifier: MIT
#include "vmp/capture/scene_random.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "engine/error.h"
#include "vmp/motion/clips.h"

namespace vmp {

namespace {

using Rng = std::mt19937_64;

float uniform(Rng& rng, float a, float b) { return std::uniform_real_distribution<float>(a, b)(rng); }
bool chance(Rng& rng, double p) { return std::bernoulli_distribution(p)(rng); }

cv::Vec3b random_colour(Rng& rng, float min_value = 20, float max_value = 255) {
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(uniform(rng, 0, 180), uniform(rng, 0, 255), uniform(rng, min_value, max_value))), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  return bgr.at<cv::Vec3b>(0, 0);
}

cv::Vec3b hair_colour(Rng& rng) {
  // HSV (OpenCV: hue 0-180): the hues of brown and blond hair, dark to light.
  const float value = uniform(rng, 0, 1) < 0.35f ? uniform(rng, 10, 50) : uniform(rng, 40, 220);
  const float saturation = value > 180 && chance(rng, 0.3) ? uniform(rng, 0, 40) : uniform(rng, 60, 200);  // grey
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(uniform(rng, 8, 24), saturation, value)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  return bgr.at<cv::Vec3b>(0, 0);
}

cv::Scalar scalar(const cv::Vec3b& c) { return cv::Scalar(c[0], c[1], c[2]); }

// Smooth noise: uniform noise on a coarse grid, scaled up (cubic), mapped between two colours.
cv::Mat noise_between(Rng& rng, int side, int cells, const cv::Vec3b& a, const cv::Vec3b& b) {
  cv::Mat coarse(std::max(2, cells), std::max(2, cells), CV_32F), fine;
  cv::RNG cvrng(rng());
  cvrng.fill(coarse, cv::RNG::UNIFORM, 0.f, 1.f);
  cv::resize(coarse, fine, cv::Size(side, side), 0, 0, cv::INTER_CUBIC);
  cv::Mat out(side, side, CV_8UC3);
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x) {
      const float t = std::clamp(fine.at<float>(y, x), 0.f, 1.f);
      for (int k = 0; k < 3; ++k) out.at<cv::Vec3b>(y, x)[k] = cv::saturate_cast<uint8_t>(a[k] + t * (b[k] - a[k]));
    }
  return out;
}

cv::Mat random_background(Rng& rng, int side, const char*& kind) {
  static const char* kinds[] = {"plain", "gradient", "noise", "stripes", "checker", "blobs"};
  const int which = int(rng() % 6);
  kind = kinds[which];
  const cv::Vec3b a = random_colour(rng), b = random_colour(rng);
  cv::Mat img(side, side, CV_8UC3, scalar(a));
  if (which == 1) {  // a linear gradient in a random direction
    const float angle = uniform(rng, 0, float(2 * M_PI)), dx = std::cos(angle), dy = std::sin(angle);
    for (int y = 0; y < side; ++y)
      for (int x = 0; x < side; ++x) {
        const float t = std::clamp(0.5f + ((x - side / 2.f) * dx + (y - side / 2.f) * dy) / side, 0.f, 1.f);
        for (int k = 0; k < 3; ++k) img.at<cv::Vec3b>(y, x)[k] = cv::saturate_cast<uint8_t>(a[k] + t * (b[k] - a[k]));
      }
  } else if (which == 2) {  // smooth noise at a random scale (clouds to grain)
    img = noise_between(rng, side, int(uniform(rng, 2, 40)), a, b);
  } else if (which == 3 || which == 4) {  // stripes or a checkerboard, turned
    const float period = uniform(rng, 0.05f, 0.5f) * side, angle = uniform(rng, 0, float(M_PI));
    const float c = std::cos(angle), s = std::sin(angle);
    for (int y = 0; y < side; ++y)
      for (int x = 0; x < side; ++x) {
        const float u = (x * c + y * s) / period, v = (-x * s + y * c) / period;
        const bool on = which == 3 ? (int(std::floor(u)) & 1) : ((int(std::floor(u)) + int(std::floor(v))) & 1);
        img.at<cv::Vec3b>(y, x) = on ? b : a;
      }
  } else if (which == 5) {  // blobs: circles and boxes of random colours, like clutter out of focus
    const int n = 8 + int(rng() % 30);
    for (int i = 0; i < n; ++i) {
      const cv::Point p(int(rng() % side), int(rng() % side));
      const int r = 2 + int(uniform(rng, 0.02f, 0.25f) * side);
      if (chance(rng, 0.5))
        cv::circle(img, p, r, scalar(random_colour(rng)), cv::FILLED, cv::LINE_AA);
      else
        cv::rectangle(img, cv::Rect(p.x - r, p.y - r / 2, 2 * r, r), scalar(random_colour(rng)), cv::FILLED);
    }
  }
  if (which >= 3 && chance(rng, 0.5)) {  // out of focus
    const int k = 1 + 2 * int(rng() % 4);
    cv::GaussianBlur(img, img, cv::Size(k, k), 0);
  }
  return img;
}

}  // namespace

std::vector<uint8_t> clothing_parts(const BodyModel& body) {
  // SMPL joints: 0 pelvis, 1-2 hips, 3 spine1, 4-5 knees, 6 spine2, 7-8 ankles, 9 spine3, 10-11 feet,
  // 12 neck, 13-14 collars, 15 head, 16-17 shoulders, 18-19 elbows, 20-21 wrists, 22-23 hands.
  static const uint8_t part_of_joint[24] = {2, 2, 2, 1, 2, 2, 1, 3, 3, 1, 3, 3, 0, 1, 1, 0, 1, 1, 0, 0, 0, 0, 0, 0};
  const kernels::SmplArrays& a = body.arrays;
  if (a.weights.size() != size_t(a.V) * 24) VMP_FAIL("clothing_parts: the body's skinning weights are not [V, 24]");
  if (a.J_regressor.size() != size_t(24) * a.V) VMP_FAIL("clothing_parts: the body's joint regressor is not [24, V]");
  const std::vector<float> rest = rest_joints_of(body);
  const float* head = &rest[3 * 15];  // the head joint at rest
  std::vector<uint8_t> parts(body.faces.size() / 3);
  for (size_t f = 0; f < parts.size(); ++f) {
    const uint32_t* c = &body.faces[3 * f];
    for (int k = 0; k < 3; ++k)
      if (c[k] >= a.V) VMP_FAIL("clothing_parts: a face names a vertex the body does not have");
    const float* w = &a.weights[size_t(c[0]) * 24];
    const int joint = int(std::max_element(w, w + 24) - w);
    parts[f] = part_of_joint[joint];
    if (joint != 15) continue;
    // Hair: above the forehead (the brows are 0.12 m above the head joint), and behind the ears down to the nape.
    double up = 0, forward = 0;
    for (int k = 0; k < 3; ++k) up += a.v_template[3 * c[k] + 1] / 3.0, forward += a.v_template[3 * c[k] + 2] / 3.0;
    up -= head[1], forward -= head[2];
    if (up > 0.135 || (forward < -0.005 && up > 0.0)) parts[f] = kHairPart;
  }
  return parts;
}

SceneLook random_look(Rng& rng, int size) {
  if (size <= 0) VMP_FAIL("random_look: the size must be positive");
  SceneLook look;
  look.size = size;
  const cv::Mat bg = random_background(rng, 2 * size, look.background_kind);
  look.background.assign(bg.data, bg.data + bg.total() * 3);
  // Skin from light to dark tones; the clothes any colour; shoes mostly dark.
  const float tone = uniform(rng, 0, 1);
  const std::array<float, 3> light_skin{205, 220, 250}, dark_skin{55, 80, 125};
  const float floor = uniform(rng, 5, 45);
  look.colour_floor = {floor, floor, floor};
  for (int k = 0; k < 3; ++k) look.colours[0][k] = light_skin[k] + tone * (dark_skin[k] - light_skin[k]) - floor;
  for (size_t part = 1; part < kHairPart; ++part) {
    const cv::Vec3b c = part == 3 ? random_colour(rng, 10, 120) : random_colour(rng);
    for (int k = 0; k < 3; ++k) look.colours[part][k] = std::max(0.f, float(c[k]) - floor);
  }
  if (chance(rng, 0.2)) look.colours[2] = look.colours[1];  // one-piece clothing
  // Hair from black through browns to blond and grey, now and then none (the skin) or dyed any colour.
  cv::Vec3b hair = hair_colour(rng);
  if (chance(rng, 0.05)) hair = random_colour(rng);
  for (int k = 0; k < 3; ++k) look.colours[kHairPart][k] = std::max(0.f, float(hair[k]) - floor);
  if (chance(rng, 0.08)) look.colours[kHairPart] = look.colours[0];
  // Eyes and brows dark; lips the skin, redder and darker.
  const float dark = uniform(rng, 5, 45);
  look.colours[kEyesPart] = {dark, dark, dark * uniform(rng, 1.0f, 1.3f)};
  for (int k = 0; k < 3; ++k) look.colours[kLipsPart][k] = look.colours[0][k] * (k == 2 ? 0.85f : 0.62f);
  // Light from anywhere in front of the body's upper hemisphere of the view, some ambient.
  const float az = uniform(rng, float(-M_PI), float(M_PI)), el = uniform(rng, -0.3f, 1.4f);
  look.light = {std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az) + 0.3f};
  look.ambient = uniform(rng, 0.1f, 0.6f);
  // Something between the camera and the person now and then: up to two boxes or ellipses.
  const int occluders = chance(rng, 0.35) ? (chance(rng, 0.3) ? 2 : 1) : 0;
  for (int i = 0; i < occluders; ++i) {
    Occluder o;
    o.ellipse = chance(rng, 0.5);
    o.cx = uniform(rng, 0.1f, 0.9f), o.cy = uniform(rng, 0.1f, 0.9f);
    o.w = uniform(rng, 0.1f, 0.45f), o.h = uniform(rng, 0.1f, 0.45f);
    o.angle_deg = uniform(rng, 0, 180);
    const cv::Vec3b c = random_colour(rng);
    o.colour = {c[0], c[1], c[2]};
    o.textured = chance(rng, 0.4);
    look.occluders.push_back(o);
  }
  look.sensor_noise = chance(rng, 0.6) ? uniform(rng, 0, 8) : 0.f;
  return look;
}

SceneCamera random_camera(Rng& rng) {
  SceneCamera c;
  c.yaw_deg = uniform(rng, 0, 360);
  c.pitch_deg = uniform(rng, -15, 35);
  c.roll_deg = std::clamp(std::normal_distribution<float>(0, 5)(rng), -12.f, 12.f);
  c.view_height_m = uniform(rng, 1.9f, 2.9f);
  // Telephoto (nearly orthographic) to a wide lens close by: the field of view across the crop
  // from about 10 to 50 degrees.
  c.camera_distance_m = chance(rng, 0.25) ? 0.f : uniform(rng, 2.5f, 10.f);
  const float jitter = 0.05f * c.view_height_m;
  c.offset_x_m = std::clamp(std::normal_distribution<float>(0, jitter)(rng), -2 * jitter, 2 * jitter);
  c.offset_y_m = std::clamp(std::normal_distribution<float>(0, jitter)(rng), -2 * jitter, 2 * jitter);
  return c;
}

std::vector<float> random_betas(Rng& rng, size_t count) {
  std::normal_distribution<float> n(0, 1);
  std::vector<float> b(count);
  for (float& x : b) x = std::clamp(n(rng), -2.5f, 2.5f);
  return b;
}

std::vector<uint8_t> background_window(const SceneLook& look, int x0, int y0) {
  const int S = look.size, big = 2 * S;
  if (look.background.size() != size_t(big) * big * 3) VMP_FAIL("background_window: the look has no background");
  x0 = std::clamp(x0, 0, S), y0 = std::clamp(y0, 0, S);
  std::vector<uint8_t> out(size_t(S) * S * 3);
  for (int y = 0; y < S; ++y)
    std::copy_n(&look.background[(size_t(y0 + y) * big + x0) * 3], size_t(S) * 3, &out[size_t(y) * S * 3]);
  return out;
}

void finish_picture(std::vector<uint8_t>& bgr, const SceneLook& look, uint64_t frame_seed) {
  const int S = look.size;
  if (bgr.size() != size_t(S) * S * 3) VMP_FAIL("finish_picture: the picture is not the look's size");
  cv::Mat img(S, S, CV_8UC3, bgr.data());
  Rng rng(frame_seed);
  for (size_t i = 0; i < look.occluders.size(); ++i) {
    const Occluder& o = look.occluders[i];
    const cv::Point2f centre(o.cx * S, o.cy * S);
    const cv::Size2f sz(std::max(1.f, o.w * S), std::max(1.f, o.h * S));
    cv::Mat mask = cv::Mat::zeros(S, S, CV_8U);
    if (o.ellipse) {
      cv::ellipse(mask, cv::RotatedRect(centre, sz, o.angle_deg), cv::Scalar(255), cv::FILLED, cv::LINE_AA);
    } else {
      cv::Point2f corners[4];
      cv::RotatedRect(centre, sz, o.angle_deg).points(corners);
      cv::Point pts[4];
      for (int k = 0; k < 4; ++k) pts[k] = cv::Point(int(corners[k].x), int(corners[k].y));
      cv::fillConvexPoly(mask, pts, 4, cv::Scalar(255), cv::LINE_AA);
    }
    const cv::Vec3b c(o.colour[0], o.colour[1], o.colour[2]);
    cv::Mat fill(S, S, CV_8UC3, scalar(c));
    if (o.textured) {
      Rng patch(uint64_t(i) * 7919 + uint64_t(o.cx * 1e6));  // the same texture in every frame
      fill = noise_between(patch, S, 12, c, cv::Vec3b(255 - c[0], 255 - c[1], 255 - c[2]));
    }
    fill.copyTo(img, mask);
  }
  if (look.sensor_noise > 0) {
    cv::Mat noise(S, S, CV_32FC3);
    cv::RNG(rng()).fill(noise, cv::RNG::NORMAL, 0.f, look.sensor_noise);
    cv::Mat f;
    img.convertTo(f, CV_32FC3);
    f += noise;
    f.convertTo(img, CV_8UC3);  // saturating
  }
}

}  // namespace vmp
