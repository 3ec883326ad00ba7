// SPDX-License-Identifier: MIT
// Live capture (vmp/capture/capture_stream.h) on the bundled real clip with the shipped model and
// BlazePose full: frames pushed as fast as they are taken (the sustained rate), and each frame's wait
// from its arrival to its final pose when frames arrive at the clip's own rate. The wait is modelled
// from the same run: a frame pushed at i / fps that becomes final in the push of frame k waits
// (k - i) / fps plus that push's computing, which holds while a push computes in less than a frame's
// interval (the sustained rate above the clip's; said beside the figure when it does not).
#include <algorithm>
#include <chrono>
#include <cstdio>

#include "bench/entries.h"
#include "bench/model_weights.h"
#include "bench/shipped_capture.h"
#include "vmp/capture/capture_stream.h"
#include "vmp/landmarks/landmark_model.h"

namespace bench {

void live_capture_entries(Session& session) {
  const std::string name = "capture live, landmark model full (pose_squats.mp4)";
  if (!session.wants(name)) return;
  Row r{name, "pipeline", {}, 0, false};
  ShippedCapture shipped = shipped_capture(session.device(), "full");
  if (!shipped.model) {
    r.ok = false;
    r.note = shipped.missing;
    session.emit(std::move(r));
    return;
  }
  vmp::Model& m = *shipped.model;
  const vmp::CaptureOptions& o = shipped.options;
  vmp::FrameSource src(std::string(VMP_SOURCE_DIR) + "/vmp/data/video/pose_squats.mp4");
  std::vector<cv::Mat> frames;
  for (cv::Mat f; src.read(f);) frames.push_back(f.clone());
  const double fps = src.fps();
  // One stream, timed push by push; its frames must all come back (the check).
  auto run = [&](std::vector<double>* push_s, std::vector<size_t>* final_at) {
    vmp::CaptureStream stream(m, o);
    size_t out = 0;
    for (size_t i = 0; i < frames.size(); ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      const std::vector<vmp::StreamFrame> got = stream.push(frames[i], double(i) / fps);
      if (push_s) push_s->push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      for (const vmp::StreamFrame& f : got)
        if (final_at) (*final_at)[f.index] = i;
      out += got.size();
    }
    out += stream.finish().size();
    return out;
  };
  std::vector<double> push_s;
  std::vector<size_t> final_at(frames.size(), frames.size());
  r.verified = run(&push_s, &final_at) == frames.size();  // builds the graphs; the check
  if (!r.verified) {
    r.ok = false;
    r.note = "live capture did not give back every frame";
    session.emit(std::move(r));
    return;
  }
  // Work: the landmark model's FLOPs a frame (as the batch capture entries count it).
  r.work = graph_flops(vmp::landmarks::LandmarkModel(session.device(), o.blazepose.landmark_weights).graph().graph) *
           double(frames.size());
  r.timing.wall_ms = time_calls(session.repeat(), [&] { run(nullptr, nullptr); });
  const double sustained = frames.size() * 1000.0 / r.timing.wall_ms.median;
  r.items = double(frames.size()), r.item_unit = "frames";
  std::vector<double> waits;
  for (size_t i = 0; i < frames.size(); ++i)
    if (final_at[i] < frames.size()) waits.push_back(double(final_at[i] - i) / fps + push_s[final_at[i]]);
  std::sort(waits.begin(), waits.end());
  const double slowest_push = *std::max_element(push_s.begin(), push_s.end());
  session.emit(std::move(r));
  std::printf("  %-48s   %.1f frames/s sustained over %zu frames of 720x1280; at the clip's %.0f fps a frame waits "
              "%.2f s (median) to %.2f s (the first, while the world settles) from arrival to its final pose%s\n",
              "", sustained, frames.size(), fps, waits.empty() ? 0.0 : waits[waits.size() / 2],
              waits.empty() ? 0.0 : waits.back(),
              slowest_push > 1 / fps ? " (some pushes took longer than a frame's interval: a queue would build there)" : "");
}

}  // namespace bench
