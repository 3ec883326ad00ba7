// SPDX-License-Identifier: MIT
#include "vmp/capture/render.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "engine/error.h"
#include "vmp/io/atomic_file.h"
#include "vmp/math/geometry.h"

namespace vmp {

std::array<double, 2> project_to_image(const std::array<double, 3>& q, const RenderOptions& o) {
  const double scale = o.height / o.view_height_m;
  // Points at or behind the pinhole are pushed to just in front of it rather than mirrored.
  const double k = o.camera_distance_m > 0 ? o.camera_distance_m / std::max(0.05, o.camera_distance_m - q[2]) : 1.0;
  return {o.width / 2.0 + q[0] * k * scale, o.height / 2.0 - q[1] * k * scale};
}

std::vector<uint8_t> render_mesh(const float* v, size_t n, const std::vector<uint32_t>& f, const RenderOptions& o) {
  cv::Mat img;
  if (o.background.empty()) {
    img = cv::Mat(o.height, o.width, CV_8UC3, cv::Scalar(245, 240, 235));
  } else {
    if (o.background.size() != size_t(o.width) * o.height * 3) VMP_FAIL("render_mesh: the background is not width x height x 3");
    img = cv::Mat(o.height, o.width, CV_8UC3, const_cast<uint8_t*>(o.background.data())).clone();
  }
  const size_t faces = f.size() / 3;
  if (!o.face_parts.empty() && o.face_parts.size() != faces) VMP_FAIL("render_mesh: face_parts must hold one part per face");
  for (uint8_t part : o.face_parts)
    if (part >= o.part_colours.size()) VMP_FAIL("render_mesh: a face's part has no colour");
  const geo::Mat turn = geo::yaw_rotation(glm::radians(double(o.yaw_deg)));
  const geo::Vec center(o.center_x, o.center_y, o.center_z);
  std::vector<cv::Point3d> p(n);
  std::vector<cv::Point> px(n);
  for (size_t i = 0; i < n; ++i) {
    const geo::Vec q = turn * (geo::vec3(v + 3 * i) - center);  // the camera looks along -z
    p[i] = {q.x, q.y, q.z};
    const auto xy = project_to_image({q.x, q.y, q.z}, o);
    px[i] = cv::Point(int(std::lround(xy[0])), int(std::lround(xy[1])));
  }
  std::vector<double> depth(faces);
  for (size_t t = 0; t < faces; ++t) depth[t] = p[f[3 * t]].z + p[f[3 * t + 1]].z + p[f[3 * t + 2]].z;
  std::vector<size_t> order(faces);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return depth[a] < depth[b]; });  // far first
  cv::Point3d light(o.light[0], o.light[1], o.light[2]);
  light *= 1.0 / std::max(1e-9, std::sqrt(light.dot(light)));
  for (size_t t : order) {
    const cv::Point3d a = p[f[3 * t]], b = p[f[3 * t + 1]], c = p[f[3 * t + 2]];
    cv::Point3d nrm = (b - a).cross(c - a);
    const double len = std::sqrt(nrm.dot(nrm));
    if (len < 1e-12) continue;
    nrm *= 1.0 / len;
    const double shade = o.ambient + (1.0 - o.ambient) * std::fabs(nrm.dot(light));
    const std::array<float, 3>& base = o.part_colours[o.face_parts.empty() ? 0 : o.face_parts[t]];
    const cv::Point pts[3] = {px[f[3 * t]], px[f[3 * t + 1]], px[f[3 * t + 2]]};
    cv::fillConvexPoly(img, pts, 3,
                       cv::Scalar(base[0] * shade + o.colour_floor[0], base[1] * shade + o.colour_floor[1],
                                  base[2] * shade + o.colour_floor[2]),
                       cv::LINE_AA);
  }
  return std::vector<uint8_t>(img.data, img.data + img.total() * 3);
}

void write_png(const std::string& path, const std::vector<uint8_t>& bgr, int width, int height) {
  if (bgr.size() != size_t(width) * height * 3) VMP_FAIL("write_png: pixel buffer does not match the size");
  const cv::Mat img(height, width, CV_8UC3, const_cast<uint8_t*>(bgr.data()));
  PendingFile out(path);
  if (!cv::imwrite(out.temp(), img)) VMP_FAIL("cannot write " + out.temp());
  out.commit();
}

}  // namespace vmp
