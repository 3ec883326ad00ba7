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

std::vector<uint8_t> render_mesh(const float* v, size_t n, const std::vector<uint32_t>& f, const RenderOptions& o) {
  cv::Mat img(o.height, o.width, CV_8UC3, cv::Scalar(245, 240, 235));
  const geo::Mat turn = geo::yaw_rotation(glm::radians(double(o.yaw_deg)));
  const geo::Vec center(o.center_x, o.center_y, 0);
  const double scale = o.height / o.view_height_m;
  std::vector<cv::Point3d> p(n);
  for (size_t i = 0; i < n; ++i) {
    const geo::Vec q = turn * (geo::vec3(v + 3 * i) - center);  // the camera looks along -z
    p[i] = {q.x, q.y, q.z};
  }
  const size_t faces = f.size() / 3;
  std::vector<double> depth(faces);
  for (size_t t = 0; t < faces; ++t) depth[t] = p[f[3 * t]].z + p[f[3 * t + 1]].z + p[f[3 * t + 2]].z;
  std::vector<size_t> order(faces);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return depth[a] < depth[b]; });  // far first
  const cv::Point3d light = cv::Point3d(-0.4, 0.6, 0.7) * (1.0 / std::sqrt(0.16 + 0.36 + 0.49));
  for (size_t t : order) {
    const cv::Point3d a = p[f[3 * t]], b = p[f[3 * t + 1]], c = p[f[3 * t + 2]];
    cv::Point3d nrm = (b - a).cross(c - a);
    const double len = std::sqrt(nrm.dot(nrm));
    if (len < 1e-12) continue;
    nrm *= 1.0 / len;
    const double shade = 0.25 + 0.75 * std::fabs(nrm.dot(light));  // two-sided: the tube folds back on itself
    const cv::Point pts[3] = {
        cv::Point(int(std::lround(o.width / 2.0 + a.x * scale)), int(std::lround(o.height / 2.0 - a.y * scale))),
        cv::Point(int(std::lround(o.width / 2.0 + b.x * scale)), int(std::lround(o.height / 2.0 - b.y * scale))),
        cv::Point(int(std::lround(o.width / 2.0 + c.x * scale)), int(std::lround(o.height / 2.0 - c.y * scale)))};
    cv::fillConvexPoly(img, pts, 3, cv::Scalar(120 * shade + 40, 150 * shade + 40, 200 * shade + 30), cv::LINE_AA);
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
