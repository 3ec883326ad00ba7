// SPDX-License-Identifier: MIT
// The embedding API (vmp/vmp.h) over vmp::Model and the capture / motion-tool functions: argument
// checks, and every internal failure translated into a vmp::Error of the documented kind.
#include <opencv2/core.hpp>

#include <new>

#include "engine/device.h"
#include "engine/error.h"
#include "vmp/body/synthetic_body.h"
#include "vmp/capture/capture_pipeline.h"
#include "vmp/capture/capture_stream.h"
#include "vmp/model/model_folder.h"
#include "vmp/model/prior_tools.h"
#include "vmp/motion/clips.h"
#include "vmp/motion/smpl_bvh.h"
#include "vmp/vmp.h"

namespace vmp {

namespace {

// Runs f; engine errors become vmp::Error of `kind` unless they are device loss or out-of-memory.
template <class F>
auto guarded(Error::Kind kind, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const Error&) {
    throw;
  } catch (const engine::Error& e) {
    if (e.device_lost()) throw Error(Error::Kind::device_lost, e.what());
    if (e.out_of_memory()) throw Error(Error::Kind::out_of_memory, e.what());
    throw Error(kind, e.what());
  } catch (const std::bad_alloc&) {
    throw Error(Error::Kind::out_of_memory, "out of host memory");
  } catch (const std::exception& e) {
    throw Error(Error::Kind::internal, e.what());
  }
}

void check_motion(const MotionClip& m) {
  if (m.frames == 0) throw Error(Error::Kind::invalid_argument, "the motion has no frames");
  if (m.poses.size() != size_t(m.frames) * 72 || m.trans.size() != size_t(m.frames) * 3)
    throw Error(Error::Kind::invalid_argument, "a motion of " + std::to_string(m.frames) +
                                                   " frames needs poses [frames, 72] and trans [frames, 3]");
  if (!(m.fps > 0)) throw Error(Error::Kind::invalid_argument, "the motion's fps must be positive");
}

const BodyModel& synthetic_body() {
  static const BodyModel body = make_synthetic_body().model;
  return body;
}

}  // namespace

const char* version() { return VMP_VERSION_STRING; }

const char* kind_name(Error::Kind k) {
  switch (k) {
    case Error::Kind::invalid_argument: return "invalid_argument";
    case Error::Kind::file: return "file";
    case Error::Kind::device: return "device";
    case Error::Kind::out_of_memory: return "out_of_memory";
    case Error::Kind::device_lost: return "device_lost";
    case Error::Kind::internal: return "internal";
  }
  return "internal";
}

std::vector<DeviceDescription> list_devices() {
  return guarded(Error::Kind::device, [] {
    std::vector<DeviceDescription> out;
    for (const engine::DeviceInfo& d : engine::Device::list())
      out.push_back({d.index, d.caps.name, engine::device_type_name(d.caps.type)});
    return out;
  });
}

struct Session::Impl {
  std::unique_ptr<engine::Device> device;
  std::unique_ptr<Model> model;
  std::string weights;
  bool trained = false;
};

Session::Session(const SessionOptions& o) : impl_(std::make_unique<Impl>()) {
  if (o.model.empty() && o.config != "base" && o.config != "tiny")
    throw Error(Error::Kind::invalid_argument, "unknown config '" + o.config + "' (choose base or tiny)");
  guarded(Error::Kind::device, [&] {
    engine::DeviceOptions d;
    d.selector = o.device;
    d.validation = o.validate ? 1 : -1;
    d.log_choice = o.log_device;
    impl_->device = std::make_unique<engine::Device>(d);
  });
  guarded(Error::Kind::file, [&] { impl_->model = open_model(*impl_->device, o.model, o.config, o.body, &impl_->weights); });
  impl_->trained = !o.model.empty();
}

Session::~Session() = default;
Session::Session(Session&&) noexcept = default;
Session& Session::operator=(Session&&) noexcept = default;

std::string Session::device_name() const { return impl_->device->caps().name; }
const std::string& Session::weights() const { return impl_->weights; }
bool Session::trained() const { return impl_->trained; }
uint32_t Session::latent_size() const { return impl_->model->motion_config().d_model; }
uint32_t Session::window() const { return impl_->model->motion_config().frames; }
Model& Session::model() { return *impl_->model; }
bool Session::validating() const { return impl_->device->validation_enabled(); }
uint64_t Session::validation_messages() const { return impl_->device->validation_messages(); }
std::string Session::last_validation_message() const { return impl_->device->last_validation_message(); }

static CaptureResult to_result(VideoMotion&& r) {
  CaptureResult c;
  c.motion = std::move(r.motion);
  c.camera = std::move(r.cam);
  c.camera_rotation = r.camera_rotation;
  c.joints = std::move(r.joints);
  c.joints_2d = std::move(r.joints_2d);
  for (const Box& b : r.track.boxes) c.boxes.push_back({b.x, b.y, b.w, b.h});
  c.person_found = r.track.found;
  return c;
}

static std::vector<std::optional<Box>> boxes_of(const CaptureSettings& s) {
  std::vector<std::optional<Box>> boxes;
  for (const auto& b : s.boxes) boxes.push_back(b ? std::optional<Box>(Box{b->x, b->y, b->w, b->h}) : std::nullopt);
  return boxes;
}

static CaptureOptions options_of(const CaptureSettings& s) {
  CaptureOptions o;
  o.window = s.window, o.overlap = s.overlap, o.context = s.context, o.silhouette = s.silhouette;
  o.mirror_average = s.mirror_average;
  o.fit.iterations = s.fit_iterations;
  // A landmark lifter's BlazePose: the shipped full model (what the shipped lifter was trained on).
  const std::string landmarks = shipped_landmarks_folder();
  if (!landmarks.empty()) {
    o.blazepose.landmark_weights = landmarks + "/pose_landmark_full.safetensors";
    o.blazepose.detector_weights = landmarks + "/pose_detection.safetensors";
  }
  o.blazepose.average_mirrored_crop = s.mirrored_crop;
  return o;
}

namespace {

class LiveCaptureImpl : public LiveCapture {
 public:
  LiveCaptureImpl(Model& model, const CaptureOptions& o) : stream_(model, o) {}
  std::vector<LiveFrame> push(const Image& f, double seconds) override {
    if (f.width <= 0 || f.height <= 0 || f.bgr.size() != size_t(f.width) * f.height * 3)
      throw Error(Error::Kind::invalid_argument, "live capture: a frame must hold width x height x 3 bytes");
    const cv::Mat mat(f.height, f.width, CV_8UC3, const_cast<uint8_t*>(f.bgr.data()));
    return guarded(Error::Kind::invalid_argument, [&] { return convert(stream_.push(mat, seconds)); });
  }
  std::vector<LiveFrame> finish() override {
    return guarded(Error::Kind::invalid_argument, [&] { return convert(stream_.finish()); });
  }
  std::vector<LiveFrame> provisional() override {
    return guarded(Error::Kind::invalid_argument, [&] { return convert(stream_.provisional()); });
  }
  double latency_s() const override { return stream_.latency_s(); }
  double first_latency_s() const override { return stream_.first_latency_s(); }
  size_t skipped() const override { return stream_.skipped(); }
  std::array<float, 9> camera_rotation() const override { return stream_.camera_rotation(); }

 private:
  static std::vector<LiveFrame> convert(const std::vector<StreamFrame>& frames) {
    std::vector<LiveFrame> out;
    for (const StreamFrame& f : frames) {
      LiveFrame l;
      l.index = f.index, l.seconds = f.seconds, l.person_found = f.found, l.provisional = f.provisional;
      const MotionClip m = motion_from_features(f.features, 1, 25);
      std::copy_n(m.poses.begin(), 72, l.poses.begin());
      std::copy_n(m.trans.begin(), 3, l.trans.begin());
      l.joints = f.joints, l.joints_2d = f.joints_2d, l.camera = f.cam;
      out.push_back(l);
    }
    return out;
  }
  CaptureStream stream_;
};

}  // namespace

std::unique_ptr<LiveCapture> Session::live(const CaptureSettings& s) {
  if (!s.boxes.empty()) throw Error(Error::Kind::invalid_argument, "live capture: the landmark lifter finds the person itself: give no boxes");
  return guarded(Error::Kind::invalid_argument,
                 [&]() -> std::unique_ptr<LiveCapture> { return std::make_unique<LiveCaptureImpl>(*impl_->model, options_of(s)); });
}

CaptureResult Session::capture(const std::vector<Image>& frames, double fps, const CaptureSettings& s) {
  if (frames.empty()) throw Error(Error::Kind::invalid_argument, "capture: no frames");
  if (!(fps > 0)) throw Error(Error::Kind::invalid_argument, "capture: fps must be positive");
  if (!s.boxes.empty() && s.boxes.size() != frames.size())
    throw Error(Error::Kind::invalid_argument, "capture: " + std::to_string(s.boxes.size()) + " boxes for " +
                                                   std::to_string(frames.size()) + " frames");
  std::vector<cv::Mat> mats;
  for (size_t i = 0; i < frames.size(); ++i) {
    const Image& f = frames[i];
    if (f.width <= 0 || f.height <= 0 || f.bgr.size() != size_t(f.width) * f.height * 3)
      throw Error(Error::Kind::invalid_argument, "capture: frame " + std::to_string(i) + " must hold width x height x 3 bytes");
    if (f.width != frames[0].width || f.height != frames[0].height)
      throw Error(Error::Kind::invalid_argument, "capture: frame " + std::to_string(i) + " is not the size of frame 0");
    mats.emplace_back(f.height, f.width, CV_8UC3, const_cast<uint8_t*>(f.bgr.data()));
  }
  const std::vector<std::optional<Box>> boxes = boxes_of(s);
  return guarded(Error::Kind::invalid_argument, [&] {
    FrameSource src(std::move(mats), fps);
    return to_result(capture_video(*impl_->model, src, options_of(s), boxes));
  });
}

CaptureResult Session::capture_file(const std::string& path, const CaptureSettings& s) {
  const std::vector<std::optional<Box>> boxes = boxes_of(s);
  std::unique_ptr<FrameSource> src;
  guarded(Error::Kind::file, [&] { src = std::make_unique<FrameSource>(path); });
  return guarded(Error::Kind::file, [&] { return to_result(capture_video(*impl_->model, *src, options_of(s), boxes)); });
}

MotionClip Session::rectify(const MotionClip& m) {
  check_motion(m);
  return guarded(Error::Kind::invalid_argument, [&] { return rectify_motion(*impl_->model, m, WindowOptions{}); });
}

std::vector<float> Session::encode(const MotionClip& m) {
  check_motion(m);
  return guarded(Error::Kind::invalid_argument, [&] { return encode_start(*impl_->model, m, window()); });
}

MotionClip Session::decode(const std::vector<float>& z, uint32_t frames) {
  if (z.size() != latent_size())
    throw Error(Error::Kind::invalid_argument, "decode: z has " + std::to_string(z.size()) + " values, the latent " +
                                                   std::to_string(latent_size()));
  if (frames == 0) throw Error(Error::Kind::invalid_argument, "decode: frames must be at least 1");
  return guarded(Error::Kind::invalid_argument, [&] {
    return motion_from_features(impl_->model->decode(z, Clips{1, frames, {}}), frames, 25);
  });
}

std::vector<MotionClip> Session::sample(uint32_t n, uint32_t frames, uint64_t seed) {
  if (n == 0 || frames == 0) throw Error(Error::Kind::invalid_argument, "sample: n and frames must be at least 1");
  return guarded(Error::Kind::invalid_argument, [&] { return sample_motions(*impl_->model, n, frames, seed); });
}

void Session::pose(const MotionClip& m, std::vector<float>& joints, std::vector<float>& vertices) {
  check_motion(m);
  guarded(Error::Kind::invalid_argument, [&] {
    impl_->model->pose(posing_features(m, 0, m.frames, true), m.frames, joints, vertices);
  });
}

MotionClip read_motion(const std::string& path) {
  return guarded(Error::Kind::file, [&] { return load_motion(path, synthetic_body()); });
}

void write_motion(const std::string& path, const MotionClip& m) {
  check_motion(m);
  auto ends = [&](const char* e) { return path.size() >= 4 && path.compare(path.size() - 4, 4, e) == 0; };
  if (!ends(".npz") && !ends(".bvh")) throw Error(Error::Kind::invalid_argument, "write_motion: '" + path + "' must end in .npz or .bvh");
  guarded(Error::Kind::file, [&] {
    const bool bvh = path.size() >= 4 && path.compare(path.size() - 4, 4, ".bvh") == 0;
    if (bvh)
      write_smpl_bvh(path, m, rest_joints_of(synthetic_body(), m.betas), synthetic_body().arrays.parents);
    else
      save_motion_npz(path, m);
  });
}

}  // namespace vmp
