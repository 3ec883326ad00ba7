// SPDX-License-Identifier: MIT
// BlazePose GHUM's landmark models on the engine against the original TFLite runtime
// (@tensorflow/tfjs-tflite's WASM build, in Node), on crops of real footage (tests/data/blazepose,
// cut from ../shared/data/video/tfjs-models: see its README):
// - the engine against the committed goldens (no Node needed): landmarks within 0.05 crop pixels,
//   world points within 1e-4 m, the pose flag within 1e-4;
// - the goldens regenerated with the original runtime, when Node and the pinned npm packages are
//   there (VMP_UPDATE_GOLDENS=1 writes them instead);
// - the committed converted weights re-converted from the pinned package's .tflite, byte for byte.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <random>
#include <sstream>

#include "tests/kernel_check.h"
#include "tests/skip.h"
#include "vmp/landmarks/landmark_features.h"
#include "vmp/landmarks/landmark_model.h"
#include "vmp/landmarks/person_detector.h"
#include "vmp/landmarks/pose_tracker.h"
#include "vmp/io/sha256.h"
#include "vmp/landmarks/tflite_convert.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using vmp::landmarks::kLandmarks;

const std::string kSource = VMP_SOURCE_DIR;
const std::string kData = kSource + "/tests/data/blazepose";
const std::string kUpstream = kSource + "/vmp/landmarks/upstream/node_modules";
const std::vector<std::string> kCrops = {"squats_0.png", "squats_24.png", "squats_48.png", "pose1_70.png"};
// Whole frames letterboxed to the detector's 224x224 (a woman squatting, a person in a room, a photo).
const std::vector<std::string> kFrames = {"detector_squats_10.png", "detector_pose1_30.png", "detector_photo.png"};
constexpr size_t kTopAnchors = 10;  // the detector's goldens keep its best-scoring anchors

// The models checked: the committed conversions, and heavy converted into the build folder when the
// package is there (too large to commit).
struct ModelFiles {
  std::string name, weights, tflite;
};
std::vector<ModelFiles> models() {
  std::vector<ModelFiles> v;
  for (const char* m : {"lite", "full", "heavy"}) {
    const std::string n = m;
    v.push_back({n, kSource + "/vmp/data/landmarks/pose_landmark_" + n + ".safetensors",
                 kUpstream + "/@mediapipe/pose/pose_landmark_" + n + ".tflite"});
  }
  return v;
}

// An RGB image as the models take it: [0, 1] for the landmark models, [-1, 1] for the detector.
std::vector<float> load_image(const std::string& path, int size, bool signed_range) {
  cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR);
  if (bgr.empty() || bgr.rows != size || bgr.cols != size) throw std::runtime_error(path + ": not a square image of the model's size");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  std::vector<float> v(size_t(size) * size * 3);
  for (size_t i = 0; i < v.size(); ++i) v[i] = signed_range ? rgb.data[i] / 255.f * 2.f - 1.f : rgb.data[i] / 255.f;
  return v;
}
std::vector<float> load_crop(const std::string& path) { return load_image(path, 256, false); }
std::vector<float> load_frame(const std::string& path) { return load_image(path, 224, true); }

std::string golden_path(const std::string& model) { return kData + "/goldens_" + model + ".json"; }

bool upstream_present() {
  return fs::exists(kUpstream + "/@tensorflow/tfjs-tflite") && fs::exists(kUpstream + "/@mediapipe/pose") &&
         std::system("node --version > /dev/null 2>&1") == 0;
}

// The heavy model is converted into the build folder from the package (27 MB: not committed).
std::string weights_of(const ModelFiles& m) {
  if (fs::exists(m.weights)) return m.weights;
  if (!fs::exists(m.tflite)) return "";
  const std::string out = fs::temp_directory_path() / ("vmp_test_pose_landmark_" + m.name + ".safetensors");
  vmp::landmarks::Provenance p;
  p.source_name = "pose_landmark_" + m.name + ".tflite";
  vmp::landmarks::write_converted(m.tflite, out, p);
  return out;
}

struct Errors {
  double xyz = 0, logits = 0, world = 0, flag = 0;
};

Errors compare(const vmp::landmarks::LandmarkOutput& got, const json& want) {
  Errors e;
  for (uint32_t j = 0; j < kLandmarks; ++j)
    for (uint32_t k = 0; k < 5; ++k) {
      const double d = std::abs(double(got.landmarks[j * 5 + k]) - want["landmarks"][j * 5 + k].get<double>());
      (k < 3 ? e.xyz : e.logits) = std::max(k < 3 ? e.xyz : e.logits, d);
    }
  for (uint32_t i = 0; i < kLandmarks * 3; ++i)
    e.world = std::max(e.world, std::abs(double(got.world[i]) - want["world"][i].get<double>()));
  e.flag = std::abs(double(got.pose_flag) - want["pose_flag"].get<double>());
  return e;
}

class BlazePoseTest : public vmp_test::DeviceTest {};

TEST_F(BlazePoseTest, LandmarkModelsMatchTheOriginalRuntimeOnRealFrames) {
  for (const ModelFiles& m : models()) {
    const std::string weights = weights_of(m);
    if (weights.empty()) {
      if (m.name != "heavy") ADD_FAILURE() << m.weights << " is missing";
      else if (!fs::exists(golden_path(m.name))) ADD_FAILURE() << golden_path(m.name) << " is missing";
      else VMP_SKIP("browser", "the heavy model needs the pinned npm package (.ci/install-deps --with-blazepose)");
      continue;
    }
    const json goldens = json::parse(std::ifstream(golden_path(m.name)));
    vmp::landmarks::LandmarkModel model(dev(), weights, 1);
    EXPECT_EQ(model.metadata().at("source_sha256"), goldens["source_sha256"].get<std::string>())
        << m.name << ": the goldens were made from another file";
    Errors worst;
    for (size_t c = 0; c < kCrops.size(); ++c) {
      const auto out = model.run(load_crop(kData + "/" + kCrops[c]));
      const Errors e = compare(out[0], goldens["crops"][c]);
      EXPECT_LE(e.xyz, 0.05) << m.name << " " << kCrops[c] << ": landmark x, y, z (crop pixels)";
      EXPECT_LE(e.world, 1e-4) << m.name << " " << kCrops[c] << ": world points (m)";
      EXPECT_LE(e.flag, 1e-4) << m.name << " " << kCrops[c] << ": pose flag";
      EXPECT_LE(e.logits, 1e-2) << m.name << " " << kCrops[c] << ": visibility and presence logits";
      worst.xyz = std::max(worst.xyz, e.xyz), worst.world = std::max(worst.world, e.world);
      worst.flag = std::max(worst.flag, e.flag), worst.logits = std::max(worst.logits, e.logits);
    }
    std::printf("%s: max |engine - TFLite| over %zu real crops: landmarks %.2e px, world %.2e m, flag %.2e, "
                "visibility/presence logits %.2e (%u ADDs fused into convolutions)\n",
                m.name.c_str(), kCrops.size(), worst.xyz, worst.world, worst.flag, worst.logits, model.graph().fused_adds);
  }
}

// Runs the original runtime on every input (raw float32 files); returns its JSON.
json run_original(const std::string& tflite, const std::vector<std::vector<float>>& inputs, const std::string& tag) {
  const fs::path dir = fs::temp_directory_path() / "vmp_test_blazepose";
  fs::create_directories(dir);
  std::string cmd = "node " + kSource + "/tests/blazepose/run_tflite.js " + kUpstream + " " + tflite;
  for (size_t i = 0; i < inputs.size(); ++i) {
    const fs::path f = dir / (tag + "_" + std::to_string(i) + ".f32");
    std::ofstream(f, std::ios::binary).write(reinterpret_cast<const char*>(inputs[i].data()), std::streamsize(inputs[i].size() * 4));
    cmd += " " + f.string();
  }
  const fs::path out = dir / (tag + ".json");
  cmd += " > " + out.string() + " 2> " + (dir / "stderr.txt").string();
  if (std::system(cmd.c_str()) != 0) throw std::runtime_error("the original runtime failed: " + cmd);
  return json::parse(std::ifstream(out));
}

std::string sha256_of_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return vmp::sha256_hex(bytes.data(), bytes.size());
}

// Runs the original runtime on every crop; returns its outputs as the goldens' JSON.
json original_runtime(const ModelFiles& m) {
  std::vector<std::vector<float>> inputs;
  for (const std::string& c : kCrops) inputs.push_back(load_crop(kData + "/" + c));
  const json r = run_original(m.tflite, inputs, m.name);
  std::ifstream tfl(m.tflite, std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(tfl)), std::istreambuf_iterator<char>());
  const vmp::tflite::Model model = vmp::tflite::parse_model(bytes, m.tflite);
  const vmp::landmarks::ConvertedGraph g = vmp::landmarks::convert_tflite(model);
  json goldens;
  goldens["model"] = "pose_landmark_" + m.name + ".tflite";
  goldens["runtime"] = "@tensorflow/tfjs-tflite (WASM, one thread), tests/blazepose/run_tflite.js";
  goldens["source_sha256"] = vmp::sha256_hex(bytes.data(), bytes.size());
  goldens["crops"] = json::array();
  for (size_t c = 0; c < kCrops.size(); ++c) {
    const json& o = r["results"][c];
    json e;
    e["file"] = kCrops[c];
    for (const auto& t : g.outputs) {
      const json& v = o[t.name]["values"];
      if (t.shape == std::vector<uint32_t>{1, kLandmarks * 5}) e["landmarks"] = v;
      if (t.shape == std::vector<uint32_t>{1, 1}) e["pose_flag"] = v[0];
      if (t.shape == std::vector<uint32_t>{1, kLandmarks * 3}) e["world"] = v;
    }
    goldens["crops"].push_back(e);
  }
  return goldens;
}

TEST(BlazePoseGoldens, RegenerateWithTheOriginalRuntime) {
  if (!upstream_present())
    VMP_SKIP("browser", "node or the pinned npm packages (vmp/landmarks/upstream: .ci/install-deps --with-blazepose) are missing");
  const bool update = std::getenv("VMP_UPDATE_GOLDENS") && std::string(std::getenv("VMP_UPDATE_GOLDENS")) == "1";
  for (const ModelFiles& m : models()) {
    const json fresh = original_runtime(m);
    if (update) {
      std::ofstream(golden_path(m.name)) << fresh.dump(1) << "\n";
      std::printf("wrote %s\n", golden_path(m.name).c_str());
      continue;
    }
    const json kept = json::parse(std::ifstream(golden_path(m.name)));
    EXPECT_EQ(fresh["source_sha256"], kept["source_sha256"]) << m.name;
    double worst = 0;
    for (size_t c = 0; c < kCrops.size(); ++c)
      for (const char* key : {"landmarks", "world"})
        for (size_t i = 0; i < kept["crops"][c][key].size(); ++i)
          worst = std::max(worst, std::abs(fresh["crops"][c][key][i].get<double>() - kept["crops"][c][key][i].get<double>()));
    // The same runtime on the same inputs: only a different CPU's SIMD paths could move the last bits.
    EXPECT_LE(worst, 1e-4) << m.name << ": the original runtime no longer gives the committed goldens";
  }
}

// A committed conversion equals a fresh one of its source, made with the provenance it records.
void expect_reconversion_matches(const std::string& weights, const std::string& source, const std::string& tag) {
  const engine::SafetensorsFile kept(weights);
  vmp::landmarks::Provenance p;
  for (auto [key, field] : {std::pair<const char*, std::string*>{"source", &p.source_name}, {"package", &p.package},
                            {"license", &p.license}, {"attribution", &p.attribution}})
    *field = kept.metadata().at(key);
  const std::string out = fs::temp_directory_path() / ("vmp_reconverted_" + tag + ".safetensors");
  vmp::landmarks::write_converted(source, out, p);
  std::ifstream a(weights, std::ios::binary), b(out, std::ios::binary);
  const std::string x((std::istreambuf_iterator<char>(a)), {}), y((std::istreambuf_iterator<char>(b)), {});
  EXPECT_TRUE(x == y) << weights << " differs from a fresh conversion of " << source
                      << " (bash vmp/landmarks/convert_upstream.sh)";
}

TEST(BlazePoseWeights, CommittedConversionsMatchAReconversion) {
  if (!upstream_present())
    VMP_SKIP("browser", "the pinned npm package (vmp/landmarks/upstream: .ci/install-deps --with-blazepose) is missing");
  for (const ModelFiles& m : models())
    if (fs::exists(m.weights)) expect_reconversion_matches(m.weights, m.tflite, m.name);  // heavy is not committed
}

TEST(BlazePoseWeights, UpstreamFilesAreTheRecordedOnes) {
  if (!upstream_present())
    VMP_SKIP("browser", "the pinned npm package (vmp/landmarks/upstream: .ci/install-deps --with-blazepose) is missing");
  std::ifstream sums(kSource + "/vmp/landmarks/upstream/SHA256SUMS");
  size_t checked = 0;
  for (std::string hash, name; sums >> hash >> name; ++checked)
    EXPECT_EQ(sha256_of_file(kUpstream + "/@mediapipe/pose/" + name), hash) << name;
  EXPECT_EQ(checked, 4u) << "the three landmark models and the detector";
}

TEST(BlazePoseWeights, CommittedDetectorMatchesAReconversion) {
  if (!upstream_present())
    VMP_SKIP("browser", "the pinned npm package (vmp/landmarks/upstream: .ci/install-deps --with-blazepose) is missing");
  expect_reconversion_matches(kSource + "/vmp/data/landmarks/pose_detection.safetensors",
                              kUpstream + "/@mediapipe/pose/pose_solution_packed_assets.data", "detector");
}

// The detector: its goldens keep, per frame, the best-scoring anchors' raw outputs (box and
// keypoints in 224-pixel units, the score's logit).
const std::string kDetectorTflite = kUpstream + "/@mediapipe/pose/pose_solution_packed_assets.data";
const std::string kDetectorWeights = kSource + "/vmp/data/landmarks/pose_detection.safetensors";

json detector_goldens_from_the_original() {
  std::vector<std::vector<float>> inputs;
  for (const std::string& f : kFrames) inputs.push_back(load_frame(kData + "/" + f));
  const json r = run_original(kDetectorTflite, inputs, "detector");
  json goldens;
  goldens["model"] = "pose_detection.tflite (@mediapipe/pose's pose_solution_packed_assets.data)";
  goldens["runtime"] = "@tensorflow/tfjs-tflite (WASM, one thread), tests/blazepose/run_tflite.js";
  goldens["source_sha256"] = sha256_of_file(kDetectorTflite);
  goldens["frames"] = json::array();
  for (size_t i = 0; i < kFrames.size(); ++i) {
    std::vector<float> boxes, logits;
    for (const auto& [name, t] : r["results"][i].items()) {
      if (t["shape"] == json({1, 2254, 12})) boxes = t["values"].get<std::vector<float>>();
      if (t["shape"] == json({1, 2254, 1})) logits = t["values"].get<std::vector<float>>();
    }
    std::vector<size_t> order(logits.size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::partial_sort(order.begin(), order.begin() + kTopAnchors, order.end(), [&](size_t a, size_t b) { return logits[a] > logits[b]; });
    json top = json::array();
    for (size_t k = 0; k < kTopAnchors; ++k)
      top.push_back({{"anchor", order[k]}, {"logit", logits[order[k]]},
                     {"box", std::vector<float>(boxes.begin() + long(order[k] * 12), boxes.begin() + long(order[k] * 12 + 12))}});
    goldens["frames"].push_back({{"file", kFrames[i]}, {"top", top}});
  }
  return goldens;
}

TEST_F(BlazePoseTest, PersonDetectorMatchesTheOriginalRuntimeOnRealFrames) {
  const json goldens = json::parse(std::ifstream(kData + "/goldens_detector.json"));
  vmp::landmarks::PersonDetector detector(dev(), kDetectorWeights);
  EXPECT_EQ(detector.metadata().at("source_sha256"), goldens["source_sha256"].get<std::string>());
  double box = 0, score = 0;
  for (size_t i = 0; i < kFrames.size(); ++i) {
    std::vector<float> boxes, logits;
    const std::vector<float> input = load_frame(kData + "/" + kFrames[i]);
    detector.run(input, &boxes, &logits);
    for (const json& t : goldens["frames"][i]["top"]) {
      const size_t a = t["anchor"].get<size_t>();
      for (size_t k = 0; k < 12; ++k) box = std::max(box, std::abs(double(boxes[a * 12 + k]) - t["box"][k].get<double>()));
      auto sigmoid = [](double x) { return 1 / (1 + std::exp(-x)); };
      score = std::max(score, std::abs(sigmoid(logits[a]) - sigmoid(t["logit"].get<double>())));
    }
    // One person in each frame: the whole step finds exactly one, around the body.
    const auto found = detector.detect(input, {});
    ASSERT_EQ(found.size(), 1u) << kFrames[i];
    EXPECT_GT(found[0].score, 0.9f) << kFrames[i];
  }
  EXPECT_LE(box, 0.05) << "box and keypoint coordinates (224-pixel units)";
  EXPECT_LE(score, 1e-4) << "scores";
  std::printf("detector: max |engine - TFLite| over the %zu best anchors of %zu real frames: box and keypoints %.2e px, "
              "score %.2e\n", kTopAnchors, kFrames.size(), box, score);
}

TEST(BlazePoseGoldens, DetectorGoldensRegenerateWithTheOriginalRuntime) {
  if (!upstream_present())
    VMP_SKIP("browser", "node or the pinned npm packages (vmp/landmarks/upstream: .ci/install-deps --with-blazepose) are missing");
  const json fresh = detector_goldens_from_the_original();
  const std::string path = kData + "/goldens_detector.json";
  if (std::getenv("VMP_UPDATE_GOLDENS") && std::string(std::getenv("VMP_UPDATE_GOLDENS")) == "1") {
    std::ofstream(path) << fresh.dump(1) << "\n";
    std::printf("wrote %s\n", path.c_str());
    return;
  }
  const json kept = json::parse(std::ifstream(path));
  EXPECT_EQ(fresh["source_sha256"], kept["source_sha256"]);
  for (size_t i = 0; i < kFrames.size(); ++i)
    for (size_t k = 0; k < kTopAnchors; ++k) {
      EXPECT_EQ(fresh["frames"][i]["top"][k]["anchor"], kept["frames"][i]["top"][k]["anchor"]);
      EXPECT_NEAR(fresh["frames"][i]["top"][k]["logit"].get<double>(), kept["frames"][i]["top"][k]["logit"].get<double>(), 1e-4);
    }
}

// The whole pipeline (detector, tracking, rotated crops, landmarks, heatmap refinement, back to the
// frame, smoothing) on a real clip against another project's expected outputs: tfjs-models'
// BlazePose tests hold MediaPipe's own results for pose_squats.mp4 (vmp/data/video, Apache-2.0),
// and pass their port at 28-31 px per coordinate and 0.19-0.24 m on world points. The aim is
// 10 px on every coordinate, 2 px on average and 0.05 m; measured today (full model): 3.7 px mean,
// 50 px max (the hands, in the fastest frames), world 0.026 m mean, 0.19 m max. Frame 0, before
// any smoothing, is already 2.4 px off on average, where the model itself agrees with the original
// runtime to 5e-4 px: the expected outputs come from a MediaPipe build whose models or
// preprocessing differ from the pinned package's. The bounds below guard what is measured, with
// margin; they are not the aim.
struct PipelineErrors {
  double mean_px = 0, max_px = 0, max_world = 0, mean_world = 0;
  std::vector<double> per_landmark_mean, per_landmark_max;
  int frames = 0, lost = 0, detections = 0;
};

PipelineErrors run_pipeline_on_squats(engine::Device& device, const std::string& model, bool refine,
                                      bool mirrored_crop = false) {
  const std::string video = kSource + "/vmp/data/video/pose_squats.mp4";
  const json want = json::parse(std::ifstream(kSource + "/vmp/data/video/pose_squats.full.json"));
  const json want3d = json::parse(std::ifstream(kSource + "/vmp/data/video/pose_squats_3d.full.json"));
  vmp::landmarks::PoseTrackerOptions o;
  o.landmark_weights = kSource + "/vmp/data/landmarks/pose_landmark_" + model + ".safetensors";
  o.detector_weights = kDetectorWeights;
  o.refine_with_heatmap = refine;
  o.average_mirrored_crop = mirrored_crop;
  vmp::landmarks::PoseTracker tracker(device, o);
  cv::VideoCapture cap(video);
  PipelineErrors e;
  e.per_landmark_mean.assign(33, 0), e.per_landmark_max.assign(33, 0);
  double sum_px = 0, sum_world = 0;
  size_t n_px = 0, n_world = 0;
  for (cv::Mat frame; cap.read(frame); ++e.frames) {
    const auto pose = tracker.process(frame.data, uint32_t(frame.cols), uint32_t(frame.rows), e.frames / 5.0);  // 5 fps
    if (!pose.found) {
      ++e.lost;
      continue;
    }
    e.detections += pose.from_detector;
    const json& w = want[size_t(e.frames)];
    const json& w3 = want3d[size_t(e.frames)];
    for (size_t j = 0; j < 33; ++j) {
      for (size_t k = 0; k < 2; ++k) {
        const double d = std::abs((k ? pose.landmarks[j].y : pose.landmarks[j].x) - w[j][k].get<double>());
        sum_px += d, ++n_px;
        e.max_px = std::max(e.max_px, d);
        e.per_landmark_mean[j] += d / 2;
        e.per_landmark_max[j] = std::max(e.per_landmark_max[j], d);
      }
      for (size_t k = 0; k < 3; ++k) {
        const double d = std::abs(pose.world[j * 3 + k] - w3[j][k].get<double>());
        sum_world += d, ++n_world;
        e.max_world = std::max(e.max_world, d);
      }
    }
  }
  e.mean_px = sum_px / double(std::max<size_t>(n_px, 1));
  e.mean_world = sum_world / double(std::max<size_t>(n_world, 1));
  for (double& m : e.per_landmark_mean) m /= std::max(1, e.frames - e.lost);
  return e;
}

TEST_F(BlazePoseTest, PipelineMatchesMediaPipeOnARealClip) {
  const PipelineErrors e = run_pipeline_on_squats(dev(), "full", true);
  EXPECT_EQ(e.frames, 65);
  EXPECT_EQ(e.lost, 0) << "the woman is in every frame";
  EXPECT_LE(e.max_px, 60.0) << "every coordinate (measured 50.3 px)";
  EXPECT_LE(e.mean_px, 4.5) << "on average (measured 3.7 px)";
  EXPECT_LE(e.max_world, 0.25) << "world points (measured 0.19 m)";
  EXPECT_LE(e.mean_world, 0.035) << "world points on average (measured 0.026 m)";
  std::printf("pose_squats.mp4, full model, %d frames (%d from the detector): |vmp - MediaPipe| mean %.2f px, max %.2f px; "
              "world mean %.4f m, max %.4f m\n", e.frames, e.detections, e.mean_px, e.max_px, e.mean_world, e.max_world);
  std::printf("  per landmark, mean / max px:");
  for (size_t j = 0; j < 33; ++j) std::printf(" %zu: %.1f/%.1f", j, e.per_landmark_mean[j], e.per_landmark_max[j]);
  std::printf("\n");
}

// vmp capture's default, not MediaPipe's: the crop's mirror image averaged in. Not the same outputs as
// MediaPipe's, so only near them, on the same clip.
TEST_F(BlazePoseTest, MirroredCropAverageStaysNearMediaPipeOnARealClip) {
  const PipelineErrors e = run_pipeline_on_squats(dev(), "full", true, true);
  EXPECT_EQ(e.lost, 0);
  EXPECT_LE(e.mean_px, 4.5) << "on average (measured 3.7 px, as without it)";
  EXPECT_LE(e.mean_world, 0.035) << "world points on average (measured 0.023 m; 0.026 m without it)";
  std::printf("pose_squats.mp4, full model, mirrored crop averaged in: |vmp - MediaPipe| mean %.2f px, max %.2f px; "
              "world mean %.4f m, max %.4f m\n", e.mean_px, e.max_px, e.mean_world, e.max_world);
}

TEST(PoseGeometry, MirroredCropAndItsAverage) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> U(-1.f, 1.f);
  const uint32_t S = 256;
  // The mirrored crop's pixel u samples where the crop's S - 1 - u does, for any affine.
  for (int t = 0; t < 5; ++t) {
    std::array<float, 6> m{};
    for (float& x : m) x = 100 * U(rng);
    const auto f = vmp::landmarks::mirrored_crop_affine(m, S);
    const float u = 37, v = 201;
    EXPECT_NEAR(f[0] * u + f[1] * v + f[2], m[0] * (S - 1 - u) + m[1] * v + m[2], 1e-2);
    EXPECT_NEAR(f[3] * u + f[4] * v + f[5], m[3] * (S - 1 - u) + m[4] * v + m[5], 1e-2);
  }
  // A pose averaged with its own mirror image is itself; with another's, the mean of the two.
  auto random_pose = [&] {
    vmp::landmarks::CropPose p;
    for (auto& l : p.points) l = {0.5f + 0.4f * U(rng), 0.5f + 0.4f * U(rng), 0.2f * U(rng), 0.5f + 0.5f * U(rng), 0.5f + 0.5f * U(rng)};
    for (float& w : p.world) w = U(rng);
    return p;
  };
  auto mirror_image = [&](const vmp::landmarks::CropPose& p) {  // the pose the model would give on the mirrored crop
    vmp::landmarks::CropPose q;
    for (uint32_t j = 0; j < kLandmarks; ++j) {
      const auto& l = p.points[j];
      q.points[vmp::landmarks::mirror_landmark(j)] = {float(S - 1) / S - l.x, l.y, l.z, l.visibility, l.presence};
    }
    for (uint32_t j = 0; j < vmp::landmarks::kBodyLandmarks; ++j) {
      const uint32_t k = vmp::landmarks::mirror_landmark(j);
      q.world[k * 3] = -p.world[j * 3], q.world[k * 3 + 1] = p.world[j * 3 + 1], q.world[k * 3 + 2] = p.world[j * 3 + 2];
    }
    return q;
  };
  const vmp::landmarks::CropPose a = random_pose(), b = random_pose();
  vmp::landmarks::CropPose self = a, mean = a;
  vmp::landmarks::average_with_mirrored(self, mirror_image(a), S);
  vmp::landmarks::average_with_mirrored(mean, mirror_image(b), S);
  for (uint32_t j = 0; j < kLandmarks; ++j) {
    EXPECT_NEAR(self.points[j].x, a.points[j].x, 1e-6) << j;
    EXPECT_NEAR(self.points[j].y, a.points[j].y, 1e-6) << j;
    EXPECT_NEAR(mean.points[j].x, 0.5f * (a.points[j].x + b.points[j].x), 1e-6) << j;
    EXPECT_NEAR(mean.points[j].z, 0.5f * (a.points[j].z + b.points[j].z), 1e-6) << j;
    EXPECT_NEAR(mean.points[j].visibility, 0.5f * (a.points[j].visibility + b.points[j].visibility), 1e-6) << j;
  }
  for (size_t i = 0; i < a.world.size(); ++i) {
    EXPECT_NEAR(self.world[i], a.world[i], 1e-6) << i;
    EXPECT_NEAR(mean.world[i], 0.5f * (a.world[i] + b.world[i]), 1e-6) << i;
  }
}

TEST(PoseGeometry, RegionsCropsRefinementAndSmoothing) {
  // Hips at (100, 200), the scale point straight above: no rotation, side 2.5 x the distance.
  const vmp::landmarks::PoseRegion r = vmp::landmarks::region_from_points(100, 200, 100, 160);
  EXPECT_NEAR(r.rotation, 0, 1e-6);
  EXPECT_NEAR(r.size, 100, 1e-4);
  // The scale point to the right: the crop's up is the frame's right, a quarter turn.
  EXPECT_NEAR(vmp::landmarks::region_from_points(100, 200, 140, 200).rotation, 3.14159265 / 2, 1e-5);
  // The crop's corner pixel samples the region's corner, its middle the centre.
  const auto m = vmp::landmarks::region_affine(r, 256);
  EXPECT_NEAR(m[2], 50, 1e-4);
  EXPECT_NEAR(m[5], 150, 1e-4);
  EXPECT_NEAR(m[0] * 128 + m[1] * 128 + m[2], 100, 1e-4);
  EXPECT_NEAR(m[3] * 128 + m[4] * 128 + m[5], 200, 1e-4);
  // Heatmap refinement: a confident 3x3 blob centred on cell (20, 30) pulls the point there; an
  // unconfident map leaves it.
  std::array<vmp::landmarks::Landmark, kLandmarks> lm{};
  for (auto& l : lm) l.x = 21.5f / 64, l.y = 29.5f / 64;
  std::vector<float> heatmap(64 * 64 * kLandmarks, -20.f);
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) heatmap[size_t(((30 + dy) * 64 + 20 + dx) * int(kLandmarks))] = 10.f;  // layer 0
  vmp::landmarks::refine_with_heatmap(lm, heatmap);
  EXPECT_NEAR(lm[0].x, 20.f / 64, 1e-4);
  EXPECT_NEAR(lm[0].y, 30.f / 64, 1e-4);
  EXPECT_EQ(lm[1].x, 21.5f / 64) << "a layer whose peak is below 0.5 leaves its point";
  // One-euro: the first value passes, a constant stays, a step is followed part of the way.
  vmp::landmarks::OneEuroFilter f({0.05, 80, 1, 30});
  EXPECT_EQ(f.apply(0.0, 0.01, 5.0), 5.0);
  EXPECT_NEAR(f.apply(0.2, 0.01, 5.0), 5.0, 1e-12);
  const double stepped = f.apply(0.4, 0.01, 15.0);
  EXPECT_GT(stepped, 5.0);
  EXPECT_LT(stepped, 15.0);
  EXPECT_EQ(f.apply(0.4, 0.01, 99.0), 99.0) << "a timestamp that does not increase passes unfiltered";
}

}  // namespace

// The landmark lifter's input (vmp/landmarks/landmark_features.h, as model.py landmark_features): the box
// is the square about the points' bounding box, 1.2 times its longer side; u, v are [-1, 1] across it;
// world points and visibility pass through. Seeded points of an awkward spread (wider than tall).
TEST(LandmarkFeatures, AreTheBoxCoordinatesWorldPointsAndVisibility) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> x(100, 420), y(300, 500), w(-1, 1), p(0, 1);
  vmp::landmarks::FramePose pose;
  for (uint32_t j = 0; j < vmp::landmarks::kBodyLandmarks; ++j) {
    pose.landmarks[j].x = x(rng), pose.landmarks[j].y = y(rng), pose.landmarks[j].visibility = p(rng);
    for (int k = 0; k < 3; ++k) pose.world[j * 3 + k] = w(rng);
  }
  float x0 = 1e9f, x1 = -1e9f, y0 = 1e9f, y1 = -1e9f;
  for (uint32_t j = 0; j < vmp::landmarks::kBodyLandmarks; ++j) {
    x0 = std::min(x0, pose.landmarks[j].x), x1 = std::max(x1, pose.landmarks[j].x);
    y0 = std::min(y0, pose.landmarks[j].y), y1 = std::max(y1, pose.landmarks[j].y);
  }
  const vmp::landmarks::LandmarkBox b = vmp::landmarks::landmark_box(pose);
  EXPECT_FLOAT_EQ(b.cx, (x0 + x1) / 2);
  EXPECT_FLOAT_EQ(b.cy, (y0 + y1) / 2);
  EXPECT_FLOAT_EQ(b.side, 1.2f * (x1 - x0));  // the wider extent sets the side
  std::vector<float> f(vmp::landmarks::kBodyLandmarks * vmp::landmarks::kLandmarkFeatures);
  vmp::landmarks::landmark_features(pose, b, f.data());
  float umin = 1, umax = -1;
  for (uint32_t j = 0; j < vmp::landmarks::kBodyLandmarks; ++j) {
    const float* r = &f[j * 6];
    EXPECT_NEAR(r[0], (pose.landmarks[j].x - b.cx) / b.side * 2, 1e-6f);
    EXPECT_NEAR(r[1], (pose.landmarks[j].y - b.cy) / b.side * 2, 1e-6f);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(r[2 + k], pose.world[j * 3 + k]);
    EXPECT_EQ(r[5], pose.landmarks[j].visibility);
    umin = std::min(umin, r[0]), umax = std::max(umax, r[0]);
  }
  EXPECT_NEAR(umin, -1 / 1.2f, 1e-5f);  // the extreme points sit 1/1.2 from the centre
  EXPECT_NEAR(umax, 1 / 1.2f, 1e-5f);
}
