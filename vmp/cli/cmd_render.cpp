// SPDX-License-Identifier: MIT
// vmp render MOTION -o out.mp4|frames/ ; vmp init-model -o DIR
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "engine/error.h"
#include "vmp/capture/render.h"
#include "vmp/capture/video_frames.h"
#include "vmp/cli/commands.h"
#include "vmp/cli/common.h"
#include "vmp/io/atomic_file.h"
#include "vmp/math/geometry.h"
#include "vmp/model/model_folder.h"
#include "vmp/motion/clips.h"
#include "vmp/motion/smpl_bvh.h"

namespace vmp::cli {

namespace {

struct RenderArgs {
  CommonOptions common;
  std::string input, out;
  int width = 640, height = 480;
  std::string yaw = "auto";
  std::string labels;
  double start = 0, seconds = 0;
};

// The true joints of the rendered frames: in the camera frame (geo::camera_from_view() of the view)
// and projected into the images, as `vmp eval --capture` compares a capture with.
void write_labels(const std::string& path, const std::vector<float>& joints, uint32_t frames, double fps,
                  const RenderOptions& o, const geo::Mat& view) {
  using nlohmann::json;
  const geo::Mat camera = geo::camera_from_view() * view;
  json per_frame = json::array();
  for (uint32_t t = 0; t < frames; ++t) {
    json j3 = json::array(), j2 = json::array();
    for (int j = 0; j < 24; ++j) {
      const geo::Vec w = geo::vec3(&joints[size_t(t) * 72 + 3 * j]);
      const geo::Vec c = camera * w, q = view * w - geo::Vec(o.center_x, o.center_y, o.center_z);
      const auto xy = project_to_image({q.x, q.y, q.z}, o);
      j3.push_back({c.x, c.y, c.z});
      j2.push_back({xy[0], xy[1]});
    }
    per_frame.push_back({{"frame", t}, {"joints_3d_camera", j3}, {"joints_2d", j2}});
  }
  float R[9];
  geo::to_rows(camera, R);
  const auto& names = smpl_joint_names();
  const json doc = {{"format", "vmp labels 1"},
                    {"fps", fps},
                    {"frames", frames},
                    {"width", o.width},
                    {"height", o.height},
                    {"joint_names", std::vector<std::string>(names.begin(), names.end())},
                    {"camera_rotation", {{R[0], R[1], R[2]}, {R[3], R[4], R[5]}, {R[6], R[7], R[8]}}},
                    {"units", "joints_3d_camera: metres, camera frame (x right, y down, z forward), world -> camera by "
                              "camera_rotation; joints_2d: image pixels"},
                    {"per_frame", per_frame}};
  write_file_atomically(path, doc.dump(1) + "\n");
}

// Degrees about the vertical axis that show the walk mostly across the image, slightly towards the
// camera; a motion that stays in place is shown three-quarters from the front.
// --yaw's number, whole (std::stod would take "30x" as 30 and say only "stod" for "x").
double yaw_degrees(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v)) VMP_FAIL("--yaw takes degrees or auto, not '" + text + "'");
  return v;
}

double auto_yaw(const MotionClip& m) {
  const float dx = m.trans[3 * (m.frames - 1)] - m.trans[0], dz = m.trans[3 * (m.frames - 1) + 2] - m.trans[2];
  if (std::hypot(dx, dz) < 0.5) return 20;
  return std::atan2(dz, dx) * 180 / M_PI - 30;
}

int run_render(RenderArgs& a) {
  if (a.width < 16 || a.height < 16 || a.width > 8192 || a.height > 8192) VMP_FAIL("--size must be between 16 and 8192 pixels");
  auto device = open_device(a.common);
  Model model(*device, ModelSources{});
  model.set_body(open_body(a.common));
  MotionClip m = load_motion(a.input, *model.body());
  // The requested stretch of time.
  const uint32_t first = uint32_t(std::max(0.0, std::floor(a.start * m.fps)));
  if (first >= m.frames) VMP_FAIL("--start is past the end of the motion (" + std::to_string((m.frames - 1) / m.fps) + " s)");
  const uint32_t count = a.seconds > 0 ? std::min<uint32_t>(m.frames - first, uint32_t(std::ceil(a.seconds * m.fps))) : m.frames - first;
  const std::vector<float> features = posing_features(m, first, count, true);
  std::vector<float> joints, verts;
  model.pose(features, count, joints, verts);
  const uint32_t V = model.body()->arrays.V;

  // One fixed camera for the whole clip, framing every frame's body.
  MotionClip part = m;
  part.frames = count;
  part.trans.assign(m.trans.begin() + size_t(first) * 3, m.trans.begin() + size_t(first + count) * 3);
  const double yaw = a.yaw == "auto" ? auto_yaw(part) : yaw_degrees(a.yaw);
  const double c = std::cos(yaw * M_PI / 180), s = std::sin(yaw * M_PI / 180);
  float lo[2] = {1e30f, 1e30f}, hi[2] = {-1e30f, -1e30f};
  for (size_t v = 0; v < size_t(count) * V; ++v) {
    const float x = float(c * verts[3 * v] + s * verts[3 * v + 2]), y = verts[3 * v + 1];
    lo[0] = std::min(lo[0], x), hi[0] = std::max(hi[0], x), lo[1] = std::min(lo[1], y), hi[1] = std::max(hi[1], y);
  }
  RenderOptions o;
  o.width = a.width, o.height = a.height, o.yaw_deg = 0;
  o.view_height_m = 1.15f * std::max(hi[1] - lo[1], (hi[0] - lo[0]) * float(a.height) / float(a.width));
  o.center_x = (lo[0] + hi[0]) / 2, o.center_y = (lo[1] + hi[1]) / 2;

  std::unique_ptr<VideoSink> sink;
  if (is_video_file_name(a.out)) {  // the sink's own rule, so the two never disagree
    sink = std::make_unique<VideoSink>(a.out, m.fps, a.width, a.height);
  } else {
    check_output_folder(a.out);
    make_folder(a.out);
  }
  ProgressLine progress(a.common.quiet);
  std::vector<float> turned(size_t(V) * 3);
  for (uint32_t t = 0; t < count; ++t) {
    const float* p = &verts[size_t(t) * V * 3];
    for (uint32_t v = 0; v < V; ++v) {
      turned[3 * v] = float(c * p[3 * v] + s * p[3 * v + 2]);
      turned[3 * v + 1] = p[3 * v + 1];
      turned[3 * v + 2] = float(-s * p[3 * v] + c * p[3 * v + 2]);
    }
    std::vector<uint8_t> img = render_mesh(turned.data(), V, model.body()->faces, o);
    if (sink) {
      sink->write(cv::Mat(a.height, a.width, CV_8UC3, img.data()));
    } else {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05u.png", t);
      write_png(join(a.out, name), img, a.width, a.height);
    }
    progress.update("render", t + 1, count);
  }
  progress.done();
  if (sink) sink->finish();
  if (!a.labels.empty()) write_labels(a.labels, joints, count, m.fps, o, geo::yaw_rotation(yaw * M_PI / 180));
  check_validation(*device);
  std::printf("rendered %u frames (%.2f s at %.2f fps, %dx%d) -> %s\n", count, count / m.fps, m.fps, a.width, a.height, a.out.c_str());
  return 0;
}

struct InitArgs {
  std::string out, config = "tiny";
};

}  // namespace

Command add_render(CLI::App& app) {
  auto a = std::make_shared<RenderArgs>();
  app.add_option("input", a->input, "the motion (.npz with SMPL poses, or a CMU-skeleton .bvh)")->required();
  app.add_option("-o,--out", a->out, "a video (.mp4 / .avi) or a folder for frame_00000.png, ...")->required();
  app.add_option("--width", a->width, "image width")->capture_default_str();
  app.add_option("--height", a->height, "image height")->capture_default_str();
  app.add_option("--yaw", a->yaw, "camera turn about the vertical axis in degrees, or auto (the walk seen mostly from the side)")
      ->capture_default_str();
  app.add_option("--start", a->start, "first second of the motion to draw")->capture_default_str();
  app.add_option("--seconds", a->seconds, "how many seconds to draw (default: to the end)");
  app.add_option("--labels", a->labels, "also write the drawn body's true joints (3-D in the camera frame, 2-D in pixels) "
                                        "to this JSON file, for `vmp eval --capture`");
  add_common_options(app, a->common, false);
  add_body_option(app, a->common.body);
  return [a] { return run_render(*a); };
}

Command add_init_model(CLI::App& app) {
  auto a = std::make_shared<InitArgs>();
  app.add_option("-o,--out", a->out, "the model folder to write")->required();
  app.add_option("--config", a->config, "base (the paper's sizes, ~210 MB) or tiny (every op, small)")
      ->check(CLI::IsMember({"base", "tiny"}))
      ->capture_default_str();
  return [a] {
    write_random_model(a->out, a->config);
    std::printf("wrote a random-init '%s' model (NOT trained) to %s\n", a->config.c_str(), a->out.c_str());
    return 0;
  };
}

}  // namespace vmp::cli
