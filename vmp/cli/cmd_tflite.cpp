// SPDX-License-Identifier: MIT
// vmp convert-tflite MODEL.tflite -o OUT.safetensors: a TFLite model (BlazePose's landmark models and
// person detector from @mediapipe/pose) converted for the engine: its weights and the graph to build.
#include <cstdio>

#include "engine/error.h"
#include "engine/safetensors.h"
#include "vmp/cli/commands.h"
#include "vmp/landmarks/tflite_convert.h"

namespace vmp::cli {

namespace {

struct ConvertTfliteArgs {
  std::string in, out;
  landmarks::Provenance provenance;
};

int run_convert_tflite(ConvertTfliteArgs& a) {
  const std::string ext = ".safetensors";
  if (a.out.size() <= ext.size() || a.out.compare(a.out.size() - ext.size(), ext.size(), ext) != 0)
    VMP_FAIL("the output '" + a.out + "' must end in .safetensors");
  if (a.provenance.source_name.empty()) {
    const size_t slash = a.in.find_last_of('/');
    a.provenance.source_name = slash == std::string::npos ? a.in : a.in.substr(slash + 1);
  }
  landmarks::write_converted(a.in, a.out, a.provenance);
  const engine::SafetensorsFile f(a.out);
  uint64_t elements = 0;
  for (const engine::TensorInfo& t : f.tensors()) elements += t.elements();
  std::printf("wrote %s: %zu weight tensors, %.2f M parameters, from %s (sha256 %s)\n", a.out.c_str(), f.tensors().size(),
              double(elements) / 1e6, a.in.c_str(), f.metadata().at("source_sha256").c_str());
  return 0;
}

}  // namespace

Command add_convert_tflite(CLI::App& app) {
  auto a = std::make_shared<ConvertTfliteArgs>();
  app.add_option("model", a->in, "a .tflite model (float or fp16 weights), e.g. pose_landmark_full.tflite")->required();
  app.add_option("-o,--out", a->out, "the converted model (.safetensors: weights, and the graph in its metadata)")->required();
  app.add_option("--package", a->provenance.package, "where the model came from, written into the metadata "
                                                      "(e.g. @mediapipe/pose@0.5.1675469404)");
  app.add_option("--license", a->provenance.license, "the model's licence, written into the metadata (default: Apache-2.0)");
  app.add_option("--attribution", a->provenance.attribution, "the model's attribution, written into the metadata");
  app.add_option("--source-name", a->provenance.source_name, "the name recorded as the source (default: the file's name)");
  return [a] { return run_convert_tflite(*a); };
}

}  // namespace vmp::cli
