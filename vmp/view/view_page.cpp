// SPDX-License-Identifier: MIT
#include "vmp/view/view_page.h"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "engine/error.h"
#include "vmp/io/atomic_file.h"
#include "vmp/motion/clips.h"
#include "vmp/motion/skinned_motion.h"
#include "vmp/motion/smpl_bvh.h"
#include "vmp/version.h"
#include "vmp/view/page_template.h"

namespace vmp {
namespace {

using nlohmann::json;

std::string base64(const void* data, size_t bytes) {
  static const char digits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((bytes + 2) / 3 * 4);
  for (size_t i = 0; i < bytes; i += 3) {
    const uint32_t n = uint32_t(p[i]) << 16 | (i + 1 < bytes ? uint32_t(p[i + 1]) << 8 : 0) | (i + 2 < bytes ? p[i + 2] : 0);
    out += digits[n >> 18 & 63];
    out += digits[n >> 12 & 63];
    out += i + 1 < bytes ? digits[n >> 6 & 63] : '=';
    out += i + 2 < bytes ? digits[n & 63] : '=';
  }
  return out;
}
template <typename T>
std::string base64(const std::vector<T>& v) {
  return base64(v.data(), v.size() * sizeof(T));
}

void check_motion(const MotionClip& m, const std::string& name) {
  if (m.frames == 0 || m.poses.size() != size_t(m.frames) * 72 || m.trans.size() != size_t(m.frames) * 3)
    VMP_FAIL("vmp view: the motion '" + name + "' has no frames");
  if (!(m.fps > 0)) VMP_FAIL("vmp view: the motion '" + name + "' has no frame rate");
}

json motion_entry(const NamedMotion& n, const char* role, const BodyModel& body, const NamedMotion* reference) {
  const MotionClip& m = n.motion;
  const SkinnedMesh mesh = skinned_mesh(body, m.betas);
  const std::vector<float> joints = posed_joints(m, mesh.rest_joints, body.arrays.parents.data());
  float floor = std::numeric_limits<float>::max();
  for (size_t i = 1; i < joints.size(); i += 3) floor = std::min(floor, joints[i]);
  json e = {{"name", n.name},
            {"role", role},
            {"fps", m.fps},
            {"frames", m.frames},
            {"positions", base64(mesh.positions)},
            {"restJoints", mesh.rest_joints},
            {"rotations", base64(joint_quaternions(m))},
            {"root", base64(root_path(m, mesh.rest_joints))},
            {"floor", floor},
            {"error", nullptr},
            {"meanError", nullptr}};
  if (reference) {
    const std::vector<double> error = per_frame_joint_error(m, reference->motion, body);
    json per_frame = json::array();
    double sum = 0;
    size_t counted = 0;
    for (double x : error) {
      if (std::isnan(x)) {
        per_frame.push_back(nullptr);
      } else {
        per_frame.push_back(std::round(x * 10) / 10);
        sum += x, ++counted;
      }
    }
    e["error"] = per_frame;
    if (counted) e["meanError"] = sum / double(counted);
  }
  return e;
}

// JSON inside <script>: a '<' only appears in strings, where \u003c says the same without ever
// closing the element.
std::string script_safe(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    if (c == '<') out += "\\u003c";
    else out += c;
  }
  return out;
}

}  // namespace

bool view_page_built() { return !viewer_page_template().empty(); }

void require_view_page() {
  if (!view_page_built())
    VMP_FAIL("this vmp was built without its viewer page: three.js was not installed at build time. Run "
             "`npm ci --prefix vmp/view` (or .ci/install-deps) in the source tree, then configure and build again");
}

std::vector<double> per_frame_joint_error(const MotionClip& motion, const MotionClip& reference, const BodyModel& body) {
  const MotionClip ref = std::abs(reference.fps - motion.fps) > 1e-6 ? resample(reference, motion.fps) : reference;
  const int32_t* parents = body.arrays.parents.data();
  const std::vector<float> p = posed_joints(motion, rest_joints_of(body, motion.betas), parents);
  const std::vector<float> g = posed_joints(ref, rest_joints_of(body, ref.betas), parents);
  std::vector<double> error(motion.frames, std::numeric_limits<double>::quiet_NaN());
  for (uint32_t t = 0; t < std::min(motion.frames, ref.frames); ++t) {
    const float* a = &p[size_t(t) * 72];
    const float* b = &g[size_t(t) * 72];
    double sum = 0;
    for (int j = 0; j < 24; ++j) {
      double d2 = 0;
      for (int k = 0; k < 3; ++k) {
        const double d = (a[3 * j + k] - a[k]) - (b[3 * j + k] - b[k]);
        d2 += d * d;
      }
      sum += std::sqrt(d2);
    }
    error[t] = 1000.0 * sum / 24;
  }
  return error;
}

void write_view_page(const std::string& path, const std::vector<NamedMotion>& motions, const NamedMotion* reference,
                     const BodyModel& body, const ViewOptions& options) {
  require_view_page();
  const std::string_view page = viewer_page_template();
  if (motions.empty()) VMP_FAIL("vmp view: no motions to show");
  if (body.faces.empty()) VMP_FAIL("vmp view: the body model has no faces to make a mesh of");
  for (const auto& n : motions) check_motion(n.motion, n.name);
  if (reference) check_motion(reference->motion, reference->name);

  const auto& a = body.arrays;
  const SkinnedMesh skin = skinned_mesh(body, {});  // the skin does not depend on the shape
  json data = {{"title", options.title},
               {"generator", std::string("vmp ") + VMP_VERSION_STRING},
               {"layout", options.overlay ? "overlay" : "side"},
               {"faces", base64(body.faces)},
               {"skinIndex", base64(skin.joints)},
               {"skinWeight", base64(skin.weights)},
               {"parents", a.parents},
               {"jointNames", smpl_joint_names()},
               {"motions", json::array()}};
  for (const auto& n : motions) data["motions"].push_back(motion_entry(n, "motion", body, reference));
  if (reference) data["motions"].push_back(motion_entry(*reference, "reference", body, nullptr));

  const std::string marker = "@VMP_DATA@";
  const size_t at = page.find(marker);
  if (at == std::string_view::npos) VMP_FAIL("vmp view: the built page template has no data slot");
  std::string html;
  const std::string payload = script_safe(data.dump(-1, ' ', false, json::error_handler_t::replace));
  html.reserve(page.size() + payload.size());
  html.append(page.substr(0, at));
  html.append(payload);
  html.append(page.substr(at + marker.size()));
  write_file_atomically(path, html);
}

}  // namespace vmp
