// SPDX-License-Identifier: MIT
// vmp's embedding API: one header, no Vulkan or OpenCV types.
//
//   #include <vmp/vmp.h>
//   vmp::SessionOptions o;
//   o.model = "/path/to/model";                    // a model folder; empty: random-init weights
//   vmp::Session session(o);                       // opens a Vulkan device, loads the model
//   vmp::MotionClip clean = session.rectify(vmp::read_motion("noisy.npz"));
//   vmp::CaptureResult c = session.capture(frames, 25.0);   // frames: 8-bit BGR images
//
// Errors: every call throws vmp::Error, whose kind() says what went wrong (see each call) and whose
// what() names the file, tensor or frame; nothing calls exit().
// Ownership: a Session owns its device, weights and compiled graphs; results are plain values the
// caller owns. Lifetimes: nothing returned refers back into the Session.
// Threads: a Session is used by one thread at a time. Sessions are independent of each other: two
// threads may each run their own Session at once, on the same GPU or not. The free functions are
// thread-safe.
// The lower level, for running your own graphs of vmp's kernels: engine/executor.h, kernels/ops.h and
// vmp/model/model.h (those headers do include Vulkan's); Session::model() hands out the vmp::Model inside.
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "vmp/io/motion_clip.h"
#include "vmp/version.h"

namespace vmp {

class Model;

// The library's version, "MAJOR.MINOR.PATCH" (VMP_VERSION_STRING in vmp/version.h).
const char* version();

class Error : public std::runtime_error {
 public:
  enum class Kind {
    invalid_argument,  // a wrong shape, size, count or option in what the caller passed
    file,              // a file that is missing, unreadable, truncated or not of the expected kind
    device,            // no Vulkan driver, no device, a device selector that matches none
    out_of_memory,     // the device or host ran out of memory
    device_lost,       // the device stopped working: make a new Session
    internal,          // anything else (a bug: please report it with the message)
  };
  Error(Kind kind, const std::string& what) : std::runtime_error(what), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};
const char* kind_name(Error::Kind kind);

struct DeviceDescription {
  uint32_t index = 0;  // what SessionOptions::device takes
  std::string name, type;  // type: "discrete GPU", "integrated GPU", "virtual GPU", "CPU"
};
// The Vulkan devices on this machine. Throws Error(device) when there is no Vulkan driver.
std::vector<DeviceDescription> list_devices();

struct SessionOptions {
  std::string device;          // index or name substring; empty: VMP_DEVICE, else discrete > integrated > CPU
  bool validate = false;       // the Khronos validation layer (for debugging; slow)
  std::string model;           // a model folder (vmp/model/model_folder.h); empty: random-init weights, NOT trained
  std::string config = "base"; // the random-init weights' sizes when model is empty: "base" or "tiny"
  std::string body;            // an SMPL-format body file; empty: the folder's body.safetensors, else the synthetic body
  bool log_device = false;     // one line on stderr naming the chosen device
};

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> bgr;  // 8-bit BGR, row-major, width * height * 3 bytes (OpenCV's cv::Mat layout)
};

struct PersonBox {
  float x = 0, y = 0, w = 0, h = 0;  // pixels: top-left corner and size
};

struct CaptureSettings {
  uint32_t window = 0;   // frames per window; 0: the video encoder's maximum (16 for base)
  uint32_t overlap = 0;  // 0: a quarter of the window
  float context = 1.2f;  // crop side / the box's longer side
  std::vector<std::optional<PersonBox>> boxes;  // one per frame (none: no person); empty: HOG detector
  bool silhouette = true;  // with the detector: the person's silhouette box where the camera holds still
  bool mirror_average = true;  // landmark lifter: also each window's mirror image, the two motions averaged
  bool mirrored_crop = true;   // landmark lifter: BlazePose also on each crop mirrored, the two poses averaged
  uint32_t fit_iterations = 4;  // landmark lifter: Gauss-Newton steps fitting each window to BlazePose's image points (0: off)
};

struct CaptureResult {
  // motion: at the frames' rate; translation relative to the first frame.
  MotionClip motion;              // upright (y up; x the camera's right, level; z towards the camera)
  std::vector<float> camera;      // [T, 3]: weak-perspective [s, cx, cy] in crop coordinates
  std::array<float, 9> camera_rotation{};  // world -> camera (x right, y down, z forward), row-major
  std::vector<float> joints;      // [T, 24, 3]: SMPL joints, metres, in the motion's world
  std::vector<float> joints_2d;   // [T, 24, 2]: projected into the frames, pixels
  std::vector<PersonBox> boxes;   // [T]: the person's box used for each frame (filled, smoothed)
  std::vector<bool> person_found; // [T]: whether the detector (or the given boxes) had the person
};

// One frame of live capture: final (its motion will not change) unless `provisional`.
struct LiveFrame {
  size_t index = 0;         // the order it was pushed in (skipped frames not counted)
  double seconds = 0;       // its timestamp
  bool person_found = false;  // BlazePose found the person in it (else the nearest frame's landmarks were used)
  bool provisional = false;   // from LiveCapture::provisional(): not final yet
  std::array<float, 72> poses{};  // SMPL axis-angle, root first, in the upright world of camera_rotation()
  std::array<float, 3> trans{};   // metres, relative to the first frame
  std::array<float, 72> joints{};     // SMPL joints, metres
  std::array<float, 48> joints_2d{};  // projected into the frame, pixels
  std::array<float, 3> camera{};      // weak-perspective [s, cx, cy] in its crop
};

// Live capture with a landmark lifter (Session::live): push frames as they arrive, get back the frames
// that are final. docs/EMBEDDING.md, "Live capture", has the latency and how it compares with capture().
class LiveCapture {
 public:
  virtual ~LiveCapture() = default;
  // One 8-bit BGR frame taken at `seconds`. A frame whose timestamp is not after the previous one's is
  // skipped (skipped() counts them). Error(invalid_argument) for a frame of another size or a wrong
  // byte count, or a push after finish().
  virtual std::vector<LiveFrame> push(const Image& frame, double seconds) = 0;
  // The end of the stream: the frames not given back yet. Error(invalid_argument) if no frame had a person.
  virtual std::vector<LiveFrame> finish() = 0;
  // Low latency: every frame pushed and not final yet, posed now (provisional = true); the same frames
  // come back final later, a little different. Costs one window's computing a call.
  virtual std::vector<LiveFrame> provisional() = 0;
  virtual double latency_s() const = 0;        // the longest a frame waits (its window), computing not included
  virtual double first_latency_s() const = 0;  // the first frames wait longer: the world and body settle
  virtual size_t skipped() const = 0;
  virtual std::array<float, 9> camera_rotation() const = 0;  // world -> camera, fixed with the first final frames
};

class Session {
 public:
  // Throws Error(device) if no device matches, Error(file) for a missing or malformed model folder
  // or body file, Error(invalid_argument) for an unknown config.
  explicit Session(const SessionOptions& options = {});
  ~Session();
  Session(Session&&) noexcept;
  Session& operator=(Session&&) noexcept;

  std::string device_name() const;
  // Where the weights came from, e.g. "model folder models/vmp" or "built-in random-init 'base'
  // weights (not trained)".
  const std::string& weights() const;
  bool trained() const;           // false for the built-in random-init weights
  uint32_t latent_size() const;   // d of z
  uint32_t window() const;        // the motion prior's clip length (its config's frames)

  // Motion capture on frames of one size (Error(invalid_argument): none, mixed sizes, a wrong byte
  // count, boxes not one per frame, fps not positive). Needs the video encoder and the generator.
  CaptureResult capture(const std::vector<Image>& frames, double fps, const CaptureSettings& settings = {});
  // The same from a video file or a folder of frames (Error(file) if unreadable or empty).
  CaptureResult capture_file(const std::string& video_or_folder, const CaptureSettings& settings = {});
  // Live capture, frame by frame (Error(invalid_argument) unless the model's video encoder is a landmark
  // lifter, as the shipped capture model's is). The Session must outlive it.
  std::unique_ptr<LiveCapture> live(const CaptureSettings& settings = {});

  // The motion through the prior, window by window: same frame count and rate (Error(invalid_argument)
  // for an empty or inconsistent motion).
  MotionClip rectify(const MotionClip& motion);
  // The latent mean of the motion's first window() frames at 25 fps.
  std::vector<float> encode(const MotionClip& motion);
  // z [latent_size()] -> `frames` frames at 25 fps.
  MotionClip decode(const std::vector<float>& z, uint32_t frames);
  // n motions from z ~ N(0, I), seeded.
  std::vector<MotionClip> sample(uint32_t n, uint32_t frames, uint64_t seed = 0);
  // SMPL joints [T, 24, 3] and vertices [T, V, 3] of a motion, with its translation.
  void pose(const MotionClip& motion, std::vector<float>& joints, std::vector<float>& vertices);

  // With the validation layer on (SessionOptions::validate, or VMP_VALIDATE): how many messages it has
  // reported on this Session's device so far, and the last one. 0 and "" when it is off.
  bool validating() const;
  uint64_t validation_messages() const;
  std::string last_validation_message() const;

  Model& model();  // the lower level (vmp/model/model.h)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Motion files: .npz (AMASS-style) or .bvh (read: CMU skeleton, retargeted onto the synthetic body;
// write: the SMPL skeleton). Throws Error(file).
MotionClip read_motion(const std::string& path);
void write_motion(const std::string& path, const MotionClip& motion);

}  // namespace vmp
