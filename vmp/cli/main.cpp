// SPDX-License-Identifier: MIT
// vmp: motion capture from video, and the motion prior's tools, on any Vulkan device.
#include <cstdio>
#include <map>
#include <memory>

#include "engine/error.h"
#include "vmp/cli/commands.h"
#include "vmp/io/atomic_file.h"
#include "vmp/version.h"

int main(int argc, char** argv) {
  CLI::App app{"vmp " VMP_VERSION_STRING
               ": video-based human motion capture with the Variational Motion Prior, on any Vulkan device\n"
               "(a GPU, or Mesa's lavapipe on the CPU). Run `vmp COMMAND --help` for each command."};
  app.set_version_flag("--version", "vmp " VMP_VERSION_STRING);
  app.require_subcommand(1);
  std::map<CLI::App*, vmp::cli::Command> commands;
  auto add = [&](vmp::cli::Command (*f)(CLI::App&), const char* name, const char* help) {
    CLI::App* sub = app.add_subcommand(name, help);
    commands[sub] = f(*sub);
  };
  add(vmp::cli::add_capture, "capture", "motion capture from a video or a folder of frames -> .npz, .json, .bvh (+ overlay video)");
  add(vmp::cli::add_rectify, "rectify", "clean up a noisy motion (.npz / .bvh) by encoding it into the prior and decoding it");
  add(vmp::cli::add_sample, "sample", "decode random latents into new motions");
  add(vmp::cli::add_interpolate, "interpolate", "decode a path in latent space between two motions");
  add(vmp::cli::add_convert, "convert", "a motion capture .bvh (CMU, Bandai Namco, or any rig with --rig) or an AMASS .npz to an SMPL .npz (and .bvh, .glb)");
  add(vmp::cli::add_view, "view", "a page that plays motions on the body in a browser (side by side, with their errors against a reference)");
  add(vmp::cli::add_dataset, "dataset", "a training set from folders of motion files: converted, split by take, summarised");
  add(vmp::cli::add_render, "render", "draw a motion's body mesh into a video or a folder of frames");
  add(vmp::cli::add_eval, "eval", "MPJPE, PA-MPJPE, MPVPE and acceleration error between motions (files or folders), or of the prior on a dataset's held-out clips");
  add(vmp::cli::add_frames, "frames", "chosen frames of a video side by side in one picture (.png), e.g. an overlay's");
  add(vmp::cli::add_plot, "plot", "a line chart (.png) of a CSV's columns, e.g. a training run's losses.csv");
  add(vmp::cli::add_synth, "synth", "labelled synthetic views of the body (crops, 2-D keypoints, SMPL in the camera frame) for training");
  add(vmp::cli::add_landmarks, "landmarks", "BlazePose GHUM on a video: 33 landmarks per frame in pixels and in metres (.json), tracked as MediaPipe does (+ overlay video)");
  add(vmp::cli::add_convert_tflite, "convert-tflite", "a TFLite model (BlazePose from @mediapipe/pose) to the engine's weights and graph (.safetensors)");
  add(vmp::cli::add_init_model, "init-model", "write a random-init model folder (base or tiny), for tests and as a template");
  CLI11_PARSE(app, argc, argv);
  vmp::remove_pending_files_on_signal();
  try {
    for (auto& [sub, run] : commands)
      if (sub->parsed()) return run();
  } catch (const engine::Error& e) {
    std::fprintf(stderr, "vmp: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vmp: error: %s\n", e.what());
    return 1;
  }
  return 2;
}
