// SPDX-License-Identifier: MIT
#include "vmp/motion/dataset.h"

#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "engine/error.h"
#include "vmp/io/atomic_file.h"
#include "vmp/io/json_file.h"
#include "vmp/motion/clips.h"
#include "vmp/motion/motion_kind.h"

namespace vmp {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// FNV-1a over the seed and the take: stable across runs, platforms and file lists.
double unit_hash(uint64_t seed, const std::string& take) {
  uint64_t h = 1469598103934665603ull ^ seed;
  for (unsigned char c : take) h = (h ^ c) * 1099511628211ull;
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdull;
  h ^= h >> 33;
  return double(h >> 11) / double(1ull << 53);
}

std::string lower_extension(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e;
}

// The first non-blank line of the nearest LICENSE file from the motion's folder up to the root.
std::string terms_for(const fs::path& file, const fs::path& root) {
  std::error_code ec;
  for (fs::path d = file.parent_path();; d = d.parent_path()) {
    for (const char* name : {"LICENSE", "LICENSE.txt", "LICENSE.md"}) {
      std::ifstream in(d / name);
      for (std::string line; in && std::getline(in, line);)
        if (line.find_first_not_of(" \t\r") != std::string::npos) return line.substr(0, 200);
    }
    if (d == root || !d.has_parent_path() || d.parent_path() == d || fs::equivalent(d, root, ec)) break;
  }
  return "";
}

}  // namespace

std::string take_of(const std::string& group, const std::string& stem) {
  size_t digits = 0;
  while (digits < stem.size() && std::isdigit(static_cast<unsigned char>(stem[digits]))) ++digits;
  if (digits > 0 && digits < stem.size() && stem[digits] == '_') {
    size_t end = digits + 1;
    while (end < stem.size() && std::isdigit(static_cast<unsigned char>(stem[end]))) ++end;
    if (end > digits + 1 && digits <= 6 && end - digits - 1 <= 6) {  // CMU numbers; longer ones would overflow stoi
      const int subject = std::stoi(stem.substr(0, digits)), trial = std::stoi(stem.substr(digits + 1, end - digits - 1));
      char buf[32];
      std::snprintf(buf, sizeof buf, "cmu %02d_%02d", subject, trial);
      return buf;
    }
  }
  return group + "/" + stem;
}

DatasetIndex read_dataset_index(const std::string& dir, const std::string& remedy) {
  const fs::path index = fs::path(dir) / "dataset.json";
  const json j = parse_json(read_text_file(index.string(), "'" + index.string() + "'",
                                           ": is '" + dir + "' a folder `vmp dataset` made?"),
                            index.string(), remedy.empty() ? "" : "; remove it" + remedy);
  DatasetIndex d;
  try {
    d.fps = j.value("fps", 0.0);
    for (const json& c : j.value("clips", json::array())) {
      DatasetClip x;
      x.source = c.value("source", "");
      x.group = c.value("group", "");
      x.take = c.value("take", "");
      x.file = c.value("file", "");
      x.split = c.value("split", "train");
      x.terms = c.value("terms", "");
      x.subject = c.value("subject", "");
      x.action = c.value("action", "");
      x.kind = c.value("kind", "");
      x.weight = c.value("weight", 0.0);
      x.frames = c.value("frames", 0u);
      x.minutes = c.value("minutes", 0.0);
      x.source_bytes = c.value("source_bytes", uint64_t(0));
      x.source_mtime = c.value("source_mtime", int64_t(0));
      d.clips.push_back(x);
    }
  } catch (const json::exception& e) {
    VMP_FAIL(index.string() + ": not a vmp dataset index (" + e.what() + ")" + (remedy.empty() ? "" : "; remove it" + remedy));
  }
  return d;
}

DatasetReport build_dataset(const std::vector<std::string>& roots, const std::string& out, const BodyModel& body,
                            const DatasetOptions& o) {
  if (!(o.fps > 0)) VMP_FAIL("vmp dataset: the frame rate must be positive");
  if (!(o.validation >= 0 && o.validation < 1)) VMP_FAIL("vmp dataset: the validation share must be in [0, 1)");
  std::error_code ec;
  // What an earlier run made: its takes' sides and its cached conversions.
  std::map<std::string, std::string> side_of_take;
  std::map<std::string, DatasetClip> earlier;
  const fs::path index = fs::path(out) / "dataset.json";
  if (fs::exists(index, ec)) {
    const DatasetIndex was = read_dataset_index(out, " to start the dataset afresh");
    if (was.fps != o.fps)
      VMP_FAIL(index.string() + " was made at " + std::to_string(was.fps) + " fps, not " + std::to_string(o.fps) +
               ": use another output folder, or remove it");
    for (const DatasetClip& c : was.clips) {
      side_of_take[c.take] = c.split;
      earlier[c.source] = c;
    }
  }
  // Every motion file under the roots, in a stable order.
  struct Found {
    fs::path path, root;
    std::string group;
  };
  std::vector<Found> found;
  fs::create_directories(out, ec);
  const fs::path own = fs::weakly_canonical(out, ec);
  for (const std::string& r : roots) {
    if (!fs::is_directory(r, ec)) VMP_FAIL("vmp dataset: '" + r + "' is not a folder");
    const fs::path root = fs::path(r).lexically_normal();
    for (auto it = fs::recursive_directory_iterator(root, fs::directory_options::skip_permission_denied, ec);
         it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (it->is_directory(ec) && fs::weakly_canonical(it->path(), ec) == own) {  // not our own conversions
        it.disable_recursion_pending();
        continue;
      }
      if (!it->is_regular_file(ec)) continue;
      const std::string x = lower_extension(it->path());
      if (x != ".bvh" && x != ".amc" && x != ".npz") continue;
      const fs::path rel = fs::relative(it->path(), root, ec);
      const std::string group = rel.has_parent_path() ? rel.begin()->string() : root.filename().string();
      found.push_back({it->path(), root, group});
    }
  }
  std::sort(found.begin(), found.end(), [](const Found& a, const Found& b) { return a.path < b.path; });
  if (found.empty()) VMP_FAIL("vmp dataset: no .bvh, .amc or .npz motion files under the given folders");

  DatasetReport report;
  fs::create_directories(fs::path(out) / "clips", ec);
  for (size_t i = 0; i < found.size(); ++i) {
    const Found& f = found[i];
    DatasetClip c;
    c.source = f.path.string();
    c.group = f.group;
    c.take = take_of(f.group, f.path.stem().string());
    std::string flat = fs::relative(f.path, f.root, ec).replace_extension("").string();
    std::replace(flat.begin(), flat.end(), '/', '_');
    c.file = "clips/" + f.group + "__" + flat + ".npz";
    c.terms = terms_for(f.path, f.root);
    c.source_bytes = fs::file_size(f.path, ec);
    struct stat st {};
    if (::stat(c.source.c_str(), &st) == 0) c.source_mtime = int64_t(st.st_mtime);
    const auto was = earlier.find(c.source);
    const bool cached = was != earlier.end() && was->second.source_bytes == c.source_bytes &&
                        was->second.source_mtime == c.source_mtime && was->second.file == c.file &&
                        fs::exists(fs::path(out) / c.file, ec);
    const std::string stem = f.path.stem().string();
    c.subject = subject_of(f.group, stem);
    c.action = action_of(f.group, stem);
    if (cached) {
      c.frames = was->second.frames;
      c.kind = was->second.kind;
      if (c.kind.empty()) c.kind = kind_of(c.action, load_motion((fs::path(out) / c.file).string(), body));
      ++report.cached;
    } else {
      try {
        const MotionClip m = resample(load_motion(c.source, body), o.fps);
        save_motion_npz((fs::path(out) / c.file).string(), m);
        c.frames = m.frames;
        c.kind = kind_of(c.action, m);
        ++report.converted;
      } catch (const engine::Error& e) {
        report.failures.push_back(e.what());
        if (o.progress) o.progress(i + 1, found.size());
        continue;
      }
    }
    c.minutes = c.frames / o.fps / 60;
    const auto side = side_of_take.find(c.take);
    const auto named = [](const std::vector<std::string>& names, const std::string& x) {
      return !x.empty() && std::find(names.begin(), names.end(), x) != names.end();
    };
    if (named(o.held_out_takes, c.take) || named(o.held_out_subjects, c.subject) || named(o.held_out_actions, c.action)) {
      c.split = side_of_take[c.take] = "validation";
    } else if (side != side_of_take.end()) {
      c.split = side->second;
    } else {
      c.split = unit_hash(o.seed, c.take) < o.validation ? "validation" : "train";
      side_of_take[c.take] = c.split;
    }
    report.clips.push_back(c);
    if (o.progress) o.progress(i + 1, found.size());
  }

  std::vector<WeightedClip> training;
  std::vector<DatasetClip*> training_clips;
  for (DatasetClip& c : report.clips)
    if (c.split == "train") {
      training.push_back({database_of(c.group), c.kind, c.minutes});
      training_clips.push_back(&c);
    }
  const std::vector<double> weights = balanced_weights(training);
  for (size_t i = 0; i < weights.size(); ++i) training_clips[i]->weight = weights[i];

  json clips = json::array();
  std::map<std::string, json> summary;
  for (const DatasetClip& c : report.clips) {
    clips.push_back({{"source", c.source}, {"group", c.group}, {"database", database_of(c.group)}, {"take", c.take},
                     {"file", c.file}, {"split", c.split},
                     {"subject", c.subject}, {"action", c.action}, {"kind", c.kind}, {"weight", c.weight},
                     {"frames", c.frames}, {"minutes", c.minutes}, {"terms", c.terms},
                     {"source_bytes", c.source_bytes}, {"source_mtime", c.source_mtime}});
    json& s = summary[c.group];
    if (s.is_null()) s = {{"clips", 0}, {"minutes", 0.0}, {"train_clips", 0}, {"validation_clips", 0}, {"validation_minutes", 0.0}, {"terms", c.terms}};
    s["clips"] = s["clips"].get<int>() + 1;
    s["minutes"] = s["minutes"].get<double>() + c.minutes;
    if (c.split == "validation") {
      s["validation_clips"] = s["validation_clips"].get<int>() + 1;
      s["validation_minutes"] = s["validation_minutes"].get<double>() + c.minutes;
    } else {
      s["train_clips"] = s["train_clips"].get<int>() + 1;
    }
  }
  const json doc = {{"format", "vmp dataset 1"},
                    {"fps", o.fps},
                    {"validation_share", o.validation},
                    {"seed", o.seed},
                    {"split_rule", "by take: a take is validation when it is one of held_out_takes, its subject one of "
                                   "held_out_subjects or its action one of held_out_actions, or a hash of (seed, take) "
                                   "is below the share; other takes already in this file keep their side"},
                    {"weight_rule", "training clips: each source database's share goes as the square root of its "
                                    "minutes, each kind's within it as the square root of the kind's minutes, clips "
                                    "within a (database, kind) in proportion to their length; the weights sum to 1"},
                    {"held_out_takes", o.held_out_takes},
                    {"held_out_subjects", o.held_out_subjects},
                    {"held_out_actions", o.held_out_actions},
                    {"roots", roots},
                    {"summary", summary},
                    {"failures", report.failures},
                    {"clips", clips}};
  write_file_atomically(index.string(), doc.dump(1) + "\n");
  return report;
}

}  // namespace vmp
