// SPDX-License-Identifier: MIT
// What the capture entries (batch and live) run: the shipped capture model with its body, and the
// options that give it BlazePose's shipped weights.
#pragma once
#include <memory>
#include <string>

#include "engine/device.h"
#include "vmp/capture/capture_pipeline.h"
#include "vmp/model/model.h"

namespace bench {

struct ShippedCapture {
  std::unique_ptr<vmp::Model> model;  // null when the shipped capture model or BlazePose's weights are missing
  vmp::CaptureOptions options;
  std::string missing;                // then: what is missing
};

// landmark_model: "lite", "full" or "heavy" (the shipped pose_landmark_<name>.safetensors).
ShippedCapture shipped_capture(engine::Device& device, const std::string& landmark_model);

}  // namespace bench
