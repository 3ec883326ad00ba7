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

namespace {

cv::Scalar part_colour(const RenderOptions& o, size_t part, double shade) {
  const std::array<float, 3>& base = o.part_colours[part];
  return cv::Scalar(base[0] * shade + o.colour_floor[0], base[1] * shade + o.colour_floor[1],
                    base[2] * shade + o.colour_floor[2]);
}

// One mark over the drawn mesh: anti-aliased, blended in only where the pixel shows a face that may
// carry marks, and only if it faces the camera (past grazing).
void draw_mark(cv::Mat& img, const cv::Mat& nearest_face, const RenderMark& m, const RenderOptions& o,
               const cv::Point3d& light) {
  if (m.outline.size() < 3) return;
  const geo::Mat turn = geo::yaw_rotation(glm::radians(double(o.yaw_deg)));
  const geo::Vec center(o.center_x, o.center_y, o.center_z);
  const geo::Vec out = turn * geo::vec3(m.outward.data());
  geo::Vec middle(0, 0, 0);
  constexpr int kShift = 4;  // sub-pixel outline: the marks are a few pixels across
  std::vector<cv::Point> pts;
  for (const auto& p : m.outline) {
    const geo::Vec q = turn * (geo::vec3(p.data()) - center);
    middle += q / double(m.outline.size());
    const auto xy = project_to_image({q.x, q.y, q.z}, o);
    pts.emplace_back(int(std::lround(xy[0] * (1 << kShift))), int(std::lround(xy[1] * (1 << kShift))));
  }
  const geo::Vec to_camera = o.camera_distance_m > 0 ? geo::Vec(0, 0, o.camera_distance_m) - middle : geo::Vec(0, 0, 1);
  if (glm::dot(geo::unit(out), geo::unit(to_camera)) < 0.2) return;
  cv::Rect box = cv::boundingRect(pts);
  box = cv::Rect(box.x >> kShift, box.y >> kShift, (box.width >> kShift) + 3, (box.height >> kShift) + 3) &
        cv::Rect(0, 0, img.cols, img.rows);
  if (box.empty()) return;
  for (cv::Point& p : pts) p -= cv::Point(box.x << kShift, box.y << kShift);
  cv::Mat coverage(box.size(), CV_8U, cv::Scalar(0));
  const cv::Point* outline = pts.data();
  const int count = int(pts.size());
  cv::fillPoly(coverage, &outline, &count, 1, cv::Scalar(255), cv::LINE_AA, kShift);
  const double shade = o.ambient + (1.0 - o.ambient) * std::fabs(glm::dot(geo::unit(out), geo::Vec(light.x, light.y, light.z)));
  const cv::Scalar colour = part_colour(o, m.part, shade);
  for (int y = 0; y < box.height; ++y)
    for (int x = 0; x < box.width; ++x) {
      const double a = coverage.at<uint8_t>(y, x) / 255.0;
      const int face = nearest_face.at<int32_t>(box.y + y, box.x + x);
      if (a <= 0 || face < 0 || !o.mark_surface[size_t(face)]) continue;
      cv::Vec3b& px = img.at<cv::Vec3b>(box.y + y, box.x + x);
      for (int k = 0; k < 3; ++k) px[k] = cv::saturate_cast<uint8_t>(px[k] * (1 - a) + std::clamp(colour[k], 0.0, 255.0) * a);
    }
}

}  // namespace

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
  const bool marked = !o.marks.empty();
  if (marked && o.mark_surface.size() != faces) VMP_FAIL("render_mesh: mark_surface must hold one flag per face");
  for (const RenderMark& m : o.marks)
    if (m.part >= o.part_colours.size()) VMP_FAIL("render_mesh: a mark's part has no colour");
  // Which face each pixel shows, for the marks: the last one drawn there.
  cv::Mat nearest_face = marked ? cv::Mat(o.height, o.width, CV_32S, cv::Scalar(-1)) : cv::Mat();
  for (size_t t : order) {
    const cv::Point3d a = p[f[3 * t]], b = p[f[3 * t + 1]], c = p[f[3 * t + 2]];
    cv::Point3d nrm = (b - a).cross(c - a);
    const double len = std::sqrt(nrm.dot(nrm));
    if (len < 1e-12) continue;
    nrm *= 1.0 / len;
    const double shade = o.ambient + (1.0 - o.ambient) * std::fabs(nrm.dot(light));
    const cv::Point pts[3] = {px[f[3 * t]], px[f[3 * t + 1]], px[f[3 * t + 2]]};
    cv::fillConvexPoly(img, pts, 3, part_colour(o, o.face_parts.empty() ? 0 : o.face_parts[t], shade), cv::LINE_AA);
    if (marked) cv::fillConvexPoly(nearest_face, pts, 3, cv::Scalar(double(t)), cv::LINE_8);
  }
  for (const RenderMark& m : o.marks) draw_mark(img, nearest_face, m, o, light);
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
