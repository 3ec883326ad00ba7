// SPDX-License-Identifier: MIT
// An example vmp user: rectify a motion file with the shipped prior, and capture motion from frames the
// program made itself (with random-init video weights: no trained video encoder ships yet).
//   vmp_consumer [--config tiny|base] [MOTION.npz]
#include <vmp/vmp.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

// A frame the program draws itself: a dark figure-sized block on a light background, moving right.
static vmp::Image make_frame(int t) {
  vmp::Image img;
  img.width = 160, img.height = 120;
  img.bgr.assign(size_t(img.width) * img.height * 3, 220);
  for (int y = 20; y < 110; ++y)
    for (int x = 60 + 2 * t; x < 90 + 2 * t; ++x)
      for (int c = 0; c < 3; ++c) img.bgr[(size_t(y) * img.width + x) * 3 + c] = uint8_t(40 + 30 * c);
  return img;
}

int main(int argc, char** argv) {
  std::string config = "tiny", motion_path = std::string(VMP_DATA_DIR) + "/walk_131_01.npz";
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--config") && i + 1 < argc) config = argv[++i];
    else motion_path = argv[i];
  }
  std::printf("vmp %s\n", vmp::version());
  try {
    vmp::SessionOptions options;
    options.config = config;  // no options.model: the built-in random-init weights
    vmp::Session session(options);
    std::printf("device: %s; weights: %s\n", session.device_name().c_str(), session.weights().c_str());

    // Rectify: a motion file through the trained prior that ships with vmp; same frame count and rate.
    vmp::SessionOptions prior_options;
    prior_options.model = std::string(VMP_DATA_DIR) + "/prior";
    vmp::Session prior(prior_options);
    const vmp::MotionClip motion = vmp::read_motion(motion_path);
    const vmp::MotionClip clean = prior.rectify(motion);
    std::printf("rectify (%s): %u frames at %.0f fps -> %u frames at %.0f fps\n", prior.weights().c_str(), motion.frames,
                motion.fps, clean.frames, clean.fps);

    // Capture: eight frames of our own, the person's box given per frame (no detector needed).
    std::vector<vmp::Image> frames;
    vmp::CaptureSettings settings;
    for (int t = 0; t < 8; ++t) {
      frames.push_back(make_frame(t));
      settings.boxes.push_back(vmp::PersonBox{float(60 + 2 * t), 20, 30, 90});
    }
    const vmp::CaptureResult c = session.capture(frames, 25.0, settings);
    std::printf("capture: %u frames; frame 0 pelvis at (%.3f, %.3f, %.3f) m, camera [%.3f, %.3f, %.3f]\n", c.motion.frames,
                c.joints[0], c.joints[1], c.joints[2], c.camera[0], c.camera[1], c.camera[2]);

    // A documented error: a wrong input shape.
    try {
      session.decode(std::vector<float>(3, 0.f), 16);
    } catch (const vmp::Error& e) {
      std::printf("decode with 3 values: vmp::Error %s: %s\n", vmp::kind_name(e.kind()), e.what());
    }
    return 0;
  } catch (const vmp::Error& e) {
    std::fprintf(stderr, "vmp_consumer: %s error: %s\n", vmp::kind_name(e.kind()), e.what());
    return 1;
  }
}
