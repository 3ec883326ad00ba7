// SPDX-License-Identifier: MIT
// Where a vmp::Model's weights come from on disk, and the random-init stand-in the tools run until
// trained weights are given. A model folder holds
//   motion_encoder.safetensors  motion_generator.safetensors  video_encoder.safetensors  [body.safetensors]
// each written by vmp/reference/model.py's export() (or `vmp init-model`) with its config in the
// metadata; body.safetensors is an SMPL-format body (vmp/body/body_model.h).
#pragma once
#include <string>

#include "vmp/model/model.h"

namespace vmp {

// The files of a model folder; stages whose file is absent stay empty (the calls that need them say
// so). Throws engine::Error if `dir` is not a folder or holds none of the stage files.
ModelFiles model_folder(const std::string& dir);

// PREFIX/share/vmp for a program installed in PREFIX/bin: the folder beside the running executable
// where `cmake --install` puts vmp's data. Empty if the executable's path cannot be read; the folder
// need not exist (a program run from the build tree has none).
std::string installed_share_dir();

// The motion prior that ships with vmp (vmp/data/prior: a motion encoder and generator trained by
// vmp/reference/train_prior.py), as a model folder: beside the running program (../share/vmp/prior,
// as installed) or in the source tree it was built from. Empty if neither is there.
std::string shipped_prior_folder();

// The capture model that ships with vmp (vmp/data/capture: the landmark lifter trained by
// vmp/reference/train_landmarks.py and the motion generator it was trained with), found as the prior is.
// Empty if it is not there.
std::string shipped_capture_folder();
// The paper's route, still selectable (`vmp capture --model hrnet`): the HRNet-W8 image encoder trained
// on renders of the stand-in body (vmp/data/capture_hrnet).
std::string shipped_hrnet_capture_folder();

// BlazePose's converted models that ship with vmp (vmp/data/landmarks: pose_detection and
// pose_landmark_{lite,full}.safetensors, from @mediapipe/pose by vmp/landmarks/convert_upstream.sh),
// found as the prior is. Empty if they are not there.
std::string shipped_landmarks_folder();

// Random-init weights (vmp/model/random_weights.h) of a named config, "base" (the paper's sizes) or "tiny"
// (every op, small), with the synthetic body (vmp/body/synthetic_body.h).
ModelSources random_model(const std::string& config);

// The body the tools and the embedding API pose with: the file `body` if given, else the model folder's
// body.safetensors, else the synthetic stand-in.
std::shared_ptr<const BodyModel> open_body(const std::string& body, const std::string& folder);

// A model as they open it: the folder's stages or, with `folder` empty, random_model(config); its
// body by open_body. `weights` receives one line saying where the weights came from.
std::unique_ptr<Model> open_model(engine::Device& device, const std::string& folder, const std::string& config,
                                  const std::string& body, std::string* weights);

// Writes random_model(config) as a model folder (created if missing; each file written atomically).
void write_random_model(const std::string& dir, const std::string& config);

}  // namespace vmp
