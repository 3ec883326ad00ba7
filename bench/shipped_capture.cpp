// SPDX-License-Identifier: MIT
#include "bench/shipped_capture.h"

#include <filesystem>

#include "vmp/model/model_folder.h"

namespace bench {

ShippedCapture shipped_capture(engine::Device& device, const std::string& landmark_model) {
  ShippedCapture c;
  const std::string folder = vmp::shipped_capture_folder(), landmarks = vmp::shipped_landmarks_folder();
  const std::string weights = landmarks + "/pose_landmark_" + landmark_model + ".safetensors";
  if (folder.empty() || landmarks.empty() || !std::filesystem::exists(weights)) {
    c.missing = "the shipped capture model or BlazePose's " + landmark_model + " weights are missing";
    return c;
  }
  c.model = std::make_unique<vmp::Model>(device, vmp::model_folder(folder));
  c.model->set_body(vmp::open_body("", folder));
  c.options.blazepose.landmark_weights = weights;
  c.options.blazepose.detector_weights = landmarks + "/pose_detection.safetensors";
  c.options.blazepose.average_mirrored_crop = true;  // as vmp capture runs it by default
  return c;
}

}  // namespace bench
