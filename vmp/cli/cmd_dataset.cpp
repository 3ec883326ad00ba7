// SPDX-License-Identifier: MIT
// vmp dataset ROOT... -o DIR: a training set from folder trees of motion files (vmp/motion/dataset.h).
#include <cstdio>
#include <map>

#include "engine/error.h"
#include "vmp/cli/commands.h"
#include "vmp/cli/common.h"
#include "vmp/motion/dataset.h"
#include "vmp/motion/motion_kind.h"

namespace vmp::cli {

namespace {

struct DatasetArgs {
  std::vector<std::string> roots;
  std::string out, body;
  DatasetOptions options;
  bool quiet = false;
};

int run_dataset(DatasetArgs& a) {
  CommonOptions c;
  c.body = a.body;
  const auto body = open_body(c);
  ProgressLine progress(a.quiet);
  a.options.progress = [&](size_t done, size_t total) { progress.update("converting", done, total, "files"); };
  const DatasetReport r = build_dataset(a.roots, a.out, *body, a.options);
  progress.done();
  struct Sum {
    size_t clips = 0, validation = 0;
    double minutes = 0, validation_minutes = 0;
    std::string terms;
  };
  std::map<std::string, Sum> per;
  Sum all;
  for (const DatasetClip& clip : r.clips) {
    for (Sum* s : {&per[clip.group], &all}) {
      ++s->clips;
      s->minutes += clip.minutes;
      if (clip.split == "validation") ++s->validation, s->validation_minutes += clip.minutes;
    }
    per[clip.group].terms = clip.terms;
  }
  std::printf("%-22s %6s %9s %6s %9s  %s\n", "source", "clips", "minutes", "val", "val min", "terms (nearest LICENSE)");
  for (const auto& [group, s] : per)
    std::printf("%-22s %6zu %9.1f %6zu %9.1f  %s\n", group.c_str(), s.clips, s.minutes, s.validation, s.validation_minutes,
                s.terms.empty() ? "-" : s.terms.c_str());
  std::printf("%-22s %6zu %9.1f %6zu %9.1f\n", "all", all.clips, all.minutes, all.validation, all.validation_minutes);
  std::map<std::string, Sum> per_kind;
  std::map<std::string, double> kind_weight;
  for (const DatasetClip& clip : r.clips) {
    Sum& s = per_kind[clip.kind];
    ++s.clips;
    s.minutes += clip.minutes;
    if (clip.split == "validation") ++s.validation, s.validation_minutes += clip.minutes;
    kind_weight[clip.kind] += clip.weight;
  }
  std::printf("%-22s %6s %9s %6s %9s  %s\n", "kind", "clips", "minutes", "val", "val min", "share of training draws");
  for (const std::string& kind : motion_kinds()) {
    const auto it = per_kind.find(kind);
    if (it == per_kind.end()) continue;
    const Sum& s = it->second;
    std::printf("%-22s %6zu %9.1f %6zu %9.1f  %.1f%%\n", kind.c_str(), s.clips, s.minutes, s.validation,
                s.validation_minutes, 100 * kind_weight[kind]);
  }
  std::printf("wrote %s/dataset.json (%zu converted, %zu unchanged since the last run) at %.0f fps; split by take, "
              "subject and action; training draws balanced by source and kind\n",
              a.out.c_str(), r.converted, r.cached, a.options.fps);
  for (const std::string& f : r.failures) std::fprintf(stderr, "vmp: left out: %s\n", f.c_str());
  if (!r.failures.empty())
    std::fprintf(stderr, "vmp: %zu file(s) would not convert and are not in the dataset\n", r.failures.size());
  return r.failures.empty() ? 0 : 1;
}

}  // namespace

Command add_dataset(CLI::App& app) {
  auto a = std::make_shared<DatasetArgs>();
  app.add_option("roots", a->roots, "folders to walk for .bvh, .amc (with their .asf) and AMASS-style .npz motions")
      ->required();
  app.add_option("-o,--out", a->out,
                 "the dataset folder: clips/*.npz (SMPL at --fps) and dataset.json (each clip's source, take, split, "
                 "frames, terms; a summary per source). A rerun converts only what changed and keeps every take's side")
      ->required();
  app.add_option("--fps", a->options.fps, "frame rate of the converted clips")->capture_default_str();
  app.add_option("--validation", a->options.validation, "share of takes held out for validation")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.95));
  app.add_option("--seed", a->options.seed, "which takes are held out (a hash of seed and take)")->capture_default_str();
  app.add_option("--hold-out", a->options.held_out_takes,
                 "a take always held out, as dataset.json names it (e.g. \"cmu 131_01\", the quick start clip's motion); "
                 "repeat for more");
  app.add_option("--hold-out-subject", a->options.held_out_subjects,
                 "a subject whose every take is held out, as dataset.json names it (\"hdm05 mm\", \"cmu 02\"); repeat "
                 "for more");
  app.add_option("--hold-out-action", a->options.held_out_actions,
                 "an action whose every take is held out, as dataset.json names it (an HDM05 class such as "
                 "\"rotateArmsBothBackward1Reps\", a Bandai content such as \"dash\"); repeat for more");
  add_body_option(app, a->body);
  app.add_flag("-q,--quiet", a->quiet, "no progress line");
  return [a] { return run_dataset(*a); };
}

}  // namespace vmp::cli
