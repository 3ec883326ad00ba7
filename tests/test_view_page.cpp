// SPDX-License-Identifier: MIT
// The viewer page's host side (vmp/view, vmp/motion/skinned_motion): the joints it poses against the
// SMPL layer's CPU reference, the per-frame error against the metrics' MPJPE frame by frame (with a
// reference at another rate and a shorter one), and the page itself read back: one self-contained
// file (three.js inlined, nothing loaded from elsewhere) whose data slot holds every motion in full.
// The page running in a browser is tests/browser/view_in_chromium.mjs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "body_reference.h"
#include "engine/error.h"
#include "tests/skip.h"
#include "vmp/body/synthetic_body.h"
#include "vmp/motion/clips.h"
#include "vmp/motion/metrics.h"
#include "vmp/motion/skinned_motion.h"
#include "vmp/view/view_page.h"

namespace {

using nlohmann::json;


std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::vector<uint8_t> unbase64(const std::string& s) {
  std::vector<uint8_t> out;
  uint32_t bits = 0;
  int n = 0;
  for (char c : s) {
    int v;
    if (c >= 'A' && c <= 'Z') v = c - 'A';
    else if (c >= 'a' && c <= 'z') v = c - 'a' + 26;
    else if (c >= '0' && c <= '9') v = c - '0' + 52;
    else if (c == '+') v = 62;
    else if (c == '/') v = 63;
    else break;  // '=' padding
    bits = bits << 6 | uint32_t(v);
    if ((n += 6) >= 8) out.push_back(uint8_t(bits >> (n -= 8)));
  }
  return out;
}

class ViewPage : public vmp_test::SyntheticWalkTest {
 protected:
  static const vmp::BodyModel& body() { return body_->model; }
  // The walk with every joint turned a little more each frame and the root moved: a motion unlike it.
  static vmp::MotionClip changed_walk() {
    vmp::MotionClip m = *walk_;
    for (uint32_t t = 0; t < m.frames; ++t) {
      for (int i = 3; i < 72; ++i) m.poses[size_t(t) * 72 + i] += 0.004f * float(t % 13) * float(i % 5 - 2);
      m.trans[size_t(t) * 3] += 0.01f * float(t);
    }
    return m;
  }
};

TEST_F(ViewPage, PosedJointsAreTheBodyLayers) {
  const vmp::MotionClip m = changed_walk();
  const std::vector<float> got = vmp::posed_joints(m, vmp::rest_joints_of(body(), m.betas), body().arrays.parents.data());
  const std::vector<float> want = vmp_test::reference_joints(body(), m);
  ASSERT_EQ(got.size(), want.size());
  double worst = 0;
  for (size_t i = 0; i < got.size(); ++i) worst = std::max(worst, double(std::fabs(got[i] - want[i])));
  EXPECT_LT(worst, 1e-5) << "metres";
}

TEST_F(ViewPage, PerFrameErrorIsEachFramesMpjpe) {
  const vmp::MotionClip m = changed_walk();
  // The reference at another rate and shorter: brought to the motion's rate, compared where it has
  // frames, NaN after.
  const vmp::MotionClip ref = vmp::resample(*walk_, 2 * walk_->fps, 2 * walk_->frames - 31);
  const std::vector<double> e = vmp::per_frame_joint_error(m, ref, body());
  ASSERT_EQ(e.size(), m.frames);
  const vmp::MotionClip same_rate = vmp::resample(ref, m.fps);
  const std::vector<float> p = vmp_test::reference_joints(body(), m), g = vmp_test::reference_joints(body(), same_rate);
  size_t compared = 0;
  for (uint32_t t = 0; t < m.frames; ++t) {
    if (t >= same_rate.frames) {
      EXPECT_TRUE(std::isnan(e[t])) << "frame " << t << " has no reference frame";
      continue;
    }
    const std::vector<float> pt(p.begin() + t * 72, p.begin() + (t + 1) * 72), gt(g.begin() + t * 72, g.begin() + (t + 1) * 72);
    EXPECT_NEAR(e[t], 1000 * vmp::mpjpe(pt, gt, 1, 24, {0}), 1e-3) << "frame " << t;
    ++compared;
  }
  EXPECT_GT(compared, m.frames / 2);
  EXPECT_GT(e[m.frames / 2], 5.0) << "the changed walk is not the walk";
  const std::vector<double> self = vmp::per_frame_joint_error(*walk_, *walk_, body());
  for (double x : self) EXPECT_NEAR(x, 0.0, 1e-6);
}

TEST_F(ViewPage, PageIsSelfContainedAndHoldsEveryMotion) {
  if (!vmp::view_page_built()) VMP_SKIP("browser", "this build has no viewer page: three.js was not installed (npm)");
  const std::string path = testing::TempDir() + "/view_page_test.html";
  const vmp::MotionClip changed = changed_walk();
  const vmp::NamedMotion reference{"ground truth", *walk_};
  vmp::ViewOptions options;
  options.title = "a </script> in the title";
  vmp::write_view_page(path, {{"changed", changed}, {"short", vmp::resample(*walk_, 10)}}, &reference, body(), options);
  const std::string page = slurp(path);

  // Nothing is fetched: no script or style from elsewhere, and three.js is inside.
  for (const char* outside : {"src=\"http", "src=\"//", "href=\"http", "import(", "@VMP_DATA@", "/*@THREE_JS@*/"})
    EXPECT_EQ(page.find(outside), std::string::npos) << outside;
  EXPECT_NE(page.find("const REVISION = '170'"), std::string::npos) << "three.js r170 inlined";
  EXPECT_NE(page.find("window.vmpView"), std::string::npos) << "the viewer's script inlined";

  const std::string open = "<script id=\"vmp-data\" type=\"application/json\">";
  const size_t at = page.find(open);
  ASSERT_NE(at, std::string::npos);
  const size_t end = page.find("</script>", at);
  const json data = json::parse(page.substr(at + open.size(), end - at - open.size()));
  EXPECT_EQ(data["title"], options.title) << "the title's '</script>' must not end the data early";
  EXPECT_EQ(data["layout"], "side");
  const auto& a = body().arrays;
  EXPECT_EQ(unbase64(data["faces"]).size(), body().faces.size() * 4);
  EXPECT_EQ(unbase64(data["skinIndex"]).size(), size_t(a.V) * 4);
  EXPECT_EQ(unbase64(data["skinWeight"]).size(), size_t(a.V) * 16);
  EXPECT_EQ(data["parents"].get<std::vector<int>>(), std::vector<int>(a.parents.begin(), a.parents.end()));
  ASSERT_EQ(data["motions"].size(), 3u);
  const std::vector<std::pair<std::string, const vmp::MotionClip*>> want = {{"changed", &changed}, {"ground truth", walk_}};
  for (const json& m : data["motions"]) {
    const uint32_t T = m["frames"];
    EXPECT_EQ(unbase64(m["rotations"]).size(), size_t(T) * 24 * 16) << m["name"];
    EXPECT_EQ(unbase64(m["root"]).size(), size_t(T) * 12) << m["name"];
    EXPECT_EQ(unbase64(m["positions"]).size(), size_t(a.V) * 12) << m["name"];
    EXPECT_EQ(m["restJoints"].size(), 72u);
  }
  EXPECT_EQ(data["motions"][0]["name"], "changed");
  EXPECT_EQ(data["motions"][0]["frames"], changed.frames);
  EXPECT_EQ(data["motions"][1]["fps"], 10.0);
  EXPECT_EQ(data["motions"][2]["role"], "reference");
  EXPECT_TRUE(data["motions"][2]["error"].is_null()) << "the reference has no error against itself";
  // The first motion's per-frame errors are per_frame_joint_error's, to the page's 0.1 mm.
  const std::vector<double> e = vmp::per_frame_joint_error(changed, *walk_, body());
  ASSERT_EQ(data["motions"][0]["error"].size(), e.size());
  for (size_t t = 0; t < e.size(); ++t) EXPECT_NEAR(data["motions"][0]["error"][t].get<double>(), e[t], 0.051) << t;
  EXPECT_GT(data["motions"][0]["meanError"].get<double>(), 5.0);

  // The rotations decode to the joint quaternions of the motion.
  const std::vector<uint8_t> bytes = unbase64(data["motions"][0]["rotations"]);
  const std::vector<float> q = vmp::joint_quaternions(changed);
  ASSERT_EQ(bytes.size(), q.size() * 4);
  EXPECT_EQ(std::memcmp(bytes.data(), q.data(), bytes.size()), 0);
}

TEST_F(ViewPage, NothingToShowIsAnError) {
  if (!vmp::view_page_built()) VMP_SKIP("browser", "this build has no viewer page: three.js was not installed (npm)");
  const std::string path = testing::TempDir() + "/view_page_empty.html";
  EXPECT_THROW(vmp::write_view_page(path, {}, nullptr, body(), {}), engine::Error);
  vmp::MotionClip empty;
  EXPECT_THROW(vmp::write_view_page(path, {{"empty", empty}}, nullptr, body(), {}), engine::Error);
  vmp::BodyModel faceless = body();
  faceless.faces.clear();
  EXPECT_THROW(vmp::write_view_page(path, {{"walk", *walk_}}, nullptr, faceless, {}), engine::Error);
  std::ifstream f(path);
  EXPECT_FALSE(f.good()) << "no page is left behind by a failed write";
}

}  // namespace
