// SPDX-License-Identifier: MIT
// The synthetic training views (vmp/capture/synthetic_views.h, scene_random.h): their labels agree with
// each other and with the pictures under every camera the randomisation draws (pitch, roll, box
// jitter, a pinhole lens), and the randomisation is seeded and covers what it says.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <set>
#include <string>

#include "engine/error.h"
#include "tests/kernel_check.h"
#include "vmp/body/synthetic_body.h"
#include "vmp/capture/head_marks.h"
#include "vmp/capture/render.h"
#include "vmp/capture/synthetic_views.h"
#include "vmp/math/geometry.h"
#include "vmp/math/rotations.h"
#include "vmp/motion/clips.h"

namespace {

namespace geo = vmp::geo;

class SyntheticViews : public vmp_test::DeviceTest {
 protected:
  void SetUp() override {
    DeviceTest::SetUp();
    model_ = std::make_unique<vmp::Model>(dev(), vmp::ModelSources{});
    model_->set_body(std::make_shared<const vmp::BodyModel>(vmp::make_synthetic_body().model));
    const vmp::MotionClip walk =
        vmp::resample(vmp::load_motion(std::string(VMP_SOURCE_DIR) + "/vmp/data/walk_131_01.npz", *model_->body()), 25);
    clip_.frames = 6, clip_.fps = 25;
    clip_.poses.assign(walk.poses.begin() + 20 * 72, walk.poses.begin() + 26 * 72);
    clip_.trans.assign(walk.trans.begin() + 20 * 3, walk.trans.begin() + 26 * 3);
    std::mt19937_64 rng(3);
    clip_.betas = vmp::random_betas(rng);
  }
  // The camera-frame label posed as the model poses it (no translation), projected by the label cam.
  std::vector<float> weak_perspective(const vmp::SyntheticView& v) {
    std::vector<float> joints, verts;
    model_->pose(vmp::posing_features(v.motion, 0, v.frames, false), v.frames, joints, verts);
    std::vector<float> xy(size_t(v.frames) * 48);
    for (uint32_t t = 0; t < v.frames; ++t)
      for (int j = 0; j < 24; ++j)
        for (int k = 0; k < 2; ++k)
          xy[t * 48 + 2 * j + k] = v.cam[3 * t] * (joints[t * 72 + 3 * j + k] + v.cam[3 * t + 1 + k]);
    return xy;
  }
  std::unique_ptr<vmp::Model> model_;
  vmp::MotionClip clip_;
};

vmp::SceneCamera tilted_camera() {
  vmp::SceneCamera c;
  c.yaw_deg = 70, c.pitch_deg = 25, c.roll_deg = -8, c.view_height_m = 2.4f;
  c.offset_x_m = 0.06f, c.offset_y_m = -0.05f;
  return c;
}

TEST_F(SyntheticViews, OrthographicLabelsAgreeUnderPitchRollAndJitter) {
  vmp::SyntheticViewOptions o;
  o.camera = tilted_camera();
  o.size = 96;
  const vmp::SyntheticView v = vmp::render_view(*model_, clip_, o);
  // joints_2d is exactly what the weak-perspective camera makes of the camera-frame label.
  const std::vector<float> xy = weak_perspective(v);
  for (size_t i = 0; i < xy.size(); ++i) ASSERT_NEAR(v.joints_2d[i], xy[i], 2e-5) << i;
  // The label's root rotation is the camera's C = Rx(180) Rz(roll) Rx(pitch) Ry(yaw) times the motion's.
  const geo::Mat C = geo::rows({1, 0, 0}, {0, -1, 0}, {0, 0, -1}) * geo::axis_rotation('z', glm::radians(-8.0)) *
                     geo::axis_rotation('x', glm::radians(25.0)) * geo::yaw_rotation(glm::radians(70.0));
  for (uint32_t t = 0; t < v.frames; ++t) {
    float R[9], L[9], want[9];
    vmp::rot::axis_angle_to_matrix(&clip_.poses[t * 72], R);
    vmp::rot::axis_angle_to_matrix(&v.motion.poses[t * 72], L);
    geo::to_rows(C * geo::from_rows(R), want);
    for (int k = 0; k < 9; ++k) ASSERT_NEAR(L[k], want[k], 1e-5) << "frame " << t;
    const geo::Vec tc = C * geo::vec3(&clip_.trans[3 * t]);
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(v.motion.trans[3 * t + k], tc[k], 1e-5);
  }
  EXPECT_EQ(v.motion.betas, clip_.betas);
  // The picture: the body is where the labels say. Joints lie inside the body's tubes, so nearly
  // every one projects onto a body pixel, not the plain background.
  int on_body = 0;
  for (uint32_t t = 0; t < v.frames; ++t)
    for (int j = 0; j < 24; ++j) {
      const int px = int((v.joints_2d[t * 48 + 2 * j] + 1) / 2 * o.size), py = int((v.joints_2d[t * 48 + 2 * j + 1] + 1) / 2 * o.size);
      ASSERT_TRUE(px >= 0 && py >= 0 && px < int(o.size) && py < int(o.size)) << "joint " << j << " left the crop";
      const uint8_t* c = &v.images[((size_t(t) * o.size + py) * o.size + px) * 3];
      on_body += !(c[0] == 245 && c[1] == 240 && c[2] == 235);
    }
  EXPECT_GE(on_body, int(0.9 * v.frames * 24)) << on_body << " of " << v.frames * 24;
}

TEST_F(SyntheticViews, APinholeLensBendsTheJointsAboutThePelvis) {
  vmp::SyntheticViewOptions o;
  o.camera = tilted_camera();
  o.camera.offset_x_m = o.camera.offset_y_m = 0;
  o.size = 96;
  const vmp::SyntheticView ortho = vmp::render_view(*model_, clip_, o);
  o.camera.camera_distance_m = 2.5f;
  const vmp::SyntheticView near = vmp::render_view(*model_, clip_, o);
  // The weak-perspective label is the same camera; at the pelvis (the crop's centre, the pinhole's
  // aim) perspective and orthographic agree, elsewhere they differ by up to the depth / distance.
  EXPECT_EQ(near.cam, ortho.cam);
  double most = 0;
  for (uint32_t t = 0; t < near.frames; ++t) {
    for (int k = 0; k < 2; ++k) ASSERT_NEAR(near.joints_2d[t * 48 + k], 0.0, 1e-5);
    for (int j = 1; j < 24; ++j)
      for (int k = 0; k < 2; ++k) {
        const double d = std::fabs(near.joints_2d[t * 48 + 2 * j + k] - ortho.joints_2d[t * 48 + 2 * j + k]);
        most = std::max(most, d);
        // |x| * |z| / (D - z) with |x| <= 1 and the body within 0.5 m of the pelvis's depth.
        ASSERT_LE(d, 1.0 * 0.5 / (2.5 - 0.5)) << "frame " << t << " joint " << j;
      }
  }
  EXPECT_GT(most, 5e-3) << "the lens changed nothing";
  EXPECT_NE(near.images, ortho.images);
}

TEST_F(SyntheticViews, RandomisedViewsAreSeededAndTheirLabelsHold) {
  auto draw = [&](uint64_t seed) {
    std::mt19937_64 rng(seed);
    vmp::SyntheticViewOptions o;
    o.size = 64;
    o.camera = vmp::random_camera(rng);
    o.camera.camera_distance_m = 0;  // exact weak perspective, to check the labels below
    const vmp::SceneLook look = vmp::random_look(rng, 64);
    o.look = &look;
    return vmp::render_view(*model_, clip_, o);
  };
  const vmp::SyntheticView a = draw(11), b = draw(11), c = draw(12);
  EXPECT_EQ(a.images, b.images);
  EXPECT_EQ(a.joints_2d, b.joints_2d);
  EXPECT_NE(a.images, c.images);
  const std::vector<float> xy = weak_perspective(c);
  for (size_t i = 0; i < xy.size(); ++i) ASSERT_NEAR(c.joints_2d[i], xy[i], 2e-5) << i;
}

TEST(SceneRandom, DrawsEveryKindWithinItsRanges) {
  std::mt19937_64 rng(5);
  std::set<std::string> kinds;
  int occluded = 0, pinhole = 0, noisy = 0;
  for (int i = 0; i < 120; ++i) {
    const vmp::SceneLook look = vmp::random_look(rng, 16);
    kinds.insert(look.background_kind);
    ASSERT_EQ(look.background.size(), size_t(32) * 32 * 3);
    occluded += !look.occluders.empty();
    noisy += look.sensor_noise > 0;
    EXPECT_GE(look.ambient, 0.1f);
    EXPECT_LE(look.ambient, 0.6f);
    const vmp::SceneCamera c = vmp::random_camera(rng);
    EXPECT_GE(c.pitch_deg, -15.f);
    EXPECT_LE(c.pitch_deg, 35.f);
    EXPECT_LE(std::fabs(c.roll_deg), 12.f);
    EXPECT_GE(c.yaw_deg, 0.f);
    EXPECT_LT(c.yaw_deg, 360.f);
    EXPECT_LE(std::fabs(c.offset_x_m), 0.1f * c.view_height_m + 1e-6f);
    pinhole += c.camera_distance_m > 0;
    if (c.camera_distance_m > 0) {
      EXPECT_GE(c.camera_distance_m, 2.5f);
    }
    for (float beta : vmp::random_betas(rng)) EXPECT_LE(std::fabs(beta), 2.5f);
  }
  EXPECT_EQ(kinds, (std::set<std::string>{"plain", "gradient", "noise", "stripes", "checker", "blobs"}));
  EXPECT_GT(occluded, 20);
  EXPECT_LT(occluded, 80);
  EXPECT_GT(pinhole, 60);
  EXPECT_GT(noisy, 40);
}

TEST(SceneRandom, ClothingPartsFollowTheSkinning) {
  const vmp::BodyModel body = vmp::make_synthetic_body().model;
  const std::vector<uint8_t> parts = vmp::clothing_parts(body);
  ASSERT_EQ(parts.size(), body.faces.size() / 3);
  size_t count[vmp::kClothingParts] = {};
  for (size_t f = 0; f < parts.size(); ++f) {
    ASSERT_LT(parts[f], vmp::kClothingParts);
    ++count[parts[f]];
    // The face's first vertex, by its strongest joint: the head is skin, a knee is bottoms.
    const float* w = &body.arrays.weights[size_t(body.faces[3 * f]) * 24];
    const int joint = int(std::max_element(w, w + 24) - w);
    const int want = (joint == 4 || joint == 5) ? 2 : (joint == 10 || joint == 11) ? 3 : -1;
    if (want >= 0) {
      EXPECT_EQ(parts[f], want) << "face " << f << ", joint " << joint;
    }
    if (joint == 15) {  // the head: skin in front, hair behind and on top
      EXPECT_TRUE(parts[f] == 0 || parts[f] == vmp::kHairPart) << "face " << f;
      const float z = body.arrays.v_template[3 * body.faces[3 * f] + 2];
      if (parts[f] == vmp::kHairPart) {
        EXPECT_LT(z, 0.09f) << "hair on the face, face " << f;
      }
    } else {
      EXPECT_NE(parts[f], vmp::kHairPart) << "face " << f;
    }
  }
  for (size_t p = 0; p < vmp::kHairPart; ++p) EXPECT_GT(count[p], 100u) << "part " << p;
  EXPECT_GT(count[vmp::kHairPart], 30u);
  EXPECT_EQ(count[vmp::kEyesPart] + count[vmp::kLipsPart], 0u);  // the marks' parts, not the mesh's
}

TEST(HeadMarks, SitWhereBlazePosesFacePointsAre) {
  const vmp::BodyModel body = vmp::make_synthetic_body().model;
  const vmp::HeadMarks h = vmp::head_marks(body);
  ASSERT_EQ(h.marks.size(), 5u);  // two eyes, two brows, a mouth
  const std::vector<vmp::RenderMark> placed = vmp::place_head_marks(h, body.arrays.v_template.data(), body.faces);
  ASSERT_EQ(placed.size(), 5u);
  // The head joint of the synthetic body at rest: (0, 1.56, 0.02); the eyes 0.10 m above it, 0.033 m aside.
  const float want_x[5] = {0.033f, -0.033f, 0.035f, -0.035f, 0.f}, want_y[5] = {1.66f, 1.66f, 1.681f, 1.681f, 1.59f};
  for (size_t i = 0; i < placed.size(); ++i) {
    float x = 0, y = 0;
    for (const auto& p : placed[i].outline) {
      x += p[0] / placed[i].outline.size(), y += p[1] / placed[i].outline.size();
      EXPECT_GT(p[2], 0.06f) << "mark " << i << " is not on the front of the head";
    }
    EXPECT_NEAR(x, want_x[i], 0.004f) << "mark " << i;
    EXPECT_NEAR(y, want_y[i], 0.004f) << "mark " << i;
    EXPECT_GT(placed[i].outward[2], 0.5f) << "mark " << i;
    for (const vmp::MarkAnchor& a : h.marks[i].outline) EXPECT_TRUE(h.head_faces.at(a.face)) << "mark " << i;
  }
}

// The marks show on the head from the front, not through it from behind, nor where the pixel shows
// a face that may not carry them.
TEST(HeadMarks, ShowFromTheFrontOnly) {
  const vmp::BodyModel body = vmp::make_synthetic_body().model;
  const vmp::HeadMarks h = vmp::head_marks(body);
  vmp::RenderOptions r;
  r.width = r.height = 97;
  r.view_height_m = 0.4f, r.center_y = 1.62f;
  r.face_parts = vmp::clothing_parts(body);
  r.part_colours.assign(vmp::kClothingParts, {200, 200, 200});
  r.part_colours[vmp::kEyesPart] = r.part_colours[vmp::kLipsPart] = {0, 0, 0};
  r.colour_floor = {0, 0, 0};
  r.ambient = 1.f;
  r.marks = vmp::place_head_marks(h, body.arrays.v_template.data(), body.faces);
  r.mark_surface = h.head_faces;
  auto dark_pixels = [&](float yaw_deg, bool surface) {
    r.yaw_deg = yaw_deg;
    r.mark_surface.assign(h.head_faces.size(), 0);
    if (surface) r.mark_surface = h.head_faces;
    const std::vector<uint8_t> img = vmp::render_mesh(body.arrays.v_template.data(), body.arrays.V, body.faces, r);
    int n = 0;
    for (size_t i = 0; i < img.size(); i += 3) n += img[i] < 100;
    return n;
  };
  EXPECT_GT(dark_pixels(0, true), 20);
  EXPECT_GT(dark_pixels(30, true), 20);
  EXPECT_EQ(dark_pixels(180, true), 0);
  EXPECT_EQ(dark_pixels(0, false), 0);
  r.marks[0].part = 9;
  EXPECT_THROW(dark_pixels(0, true), engine::Error);
}

}  // namespace
