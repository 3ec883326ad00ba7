// SPDX-License-Identifier: MIT
// vmp view MOTION... -o view.html: the viewer page (vmp/view) for motion files.
#include <cstdio>
#include <filesystem>
#include <map>

#include "engine/error.h"
#include "vmp/cli/commands.h"
#include "vmp/cli/common.h"
#include "vmp/motion/clips.h"
#include "vmp/view/view_page.h"

namespace vmp::cli {

namespace {

struct ViewArgs {
  std::vector<std::string> inputs, names;
  std::string out = "view.html", reference, body, title;
  bool overlay = false;
};

// Each file's stem; where two stems are the same, the parent folder's name is put before them.
std::vector<std::string> default_names(const std::vector<std::string>& paths) {
  namespace fs = std::filesystem;
  std::map<std::string, int> seen;
  for (const auto& p : paths) ++seen[fs::path(p).stem().string()];
  std::vector<std::string> names;
  for (const auto& p : paths) {
    const fs::path path(p);
    std::string name = path.stem().string();
    const std::string parent = fs::absolute(path).parent_path().filename().string();
    if (seen[name] > 1 && !parent.empty()) name = parent + "/" + name;
    names.push_back(name);
  }
  return names;
}

int run_view(ViewArgs& a) {
  if (a.out.size() < 5 || (a.out.compare(a.out.size() - 5, 5, ".html") != 0 && a.out.compare(a.out.size() - 4, 4, ".htm") != 0))
    VMP_FAIL("the page '" + a.out + "' must end in .html");
  if (!a.names.empty() && a.names.size() != a.inputs.size())
    VMP_FAIL("--name is given " + std::to_string(a.names.size()) + " times for " + std::to_string(a.inputs.size()) +
             " motions: give one name per motion, or none");
  require_view_page();
  CommonOptions c;
  c.body = a.body;
  const auto body = open_body(c);
  const std::vector<std::string> names = a.names.empty() ? default_names(a.inputs) : a.names;
  std::vector<NamedMotion> motions;
  for (size_t i = 0; i < a.inputs.size(); ++i) motions.push_back({names[i], load_motion(a.inputs[i], *body)});
  NamedMotion reference;
  if (!a.reference.empty()) reference = {"reference: " + std::filesystem::path(a.reference).stem().string(), load_motion(a.reference, *body)};
  ViewOptions options;
  options.overlay = a.overlay;
  options.title = a.title;
  for (size_t i = 0; a.title.empty() && i < motions.size(); ++i) options.title += (i ? ", " : "") + motions[i].name;
  if (a.title.empty() && !a.reference.empty()) options.title += " vs " + reference.name.substr(sizeof "reference: " - 1);
  write_view_page(a.out, motions, a.reference.empty() ? nullptr : &reference, *body, options);
  std::printf("wrote %s: %zu motion%s%s, %s; open it in a browser (it works offline)\n", a.out.c_str(), motions.size(),
              motions.size() == 1 ? "" : "s", a.reference.empty() ? "" : " and the reference",
              a.overlay ? "overlaid" : "side by side");
  return 0;
}

}  // namespace

Command add_view(CLI::App& app) {
  auto a = std::make_shared<ViewArgs>();
  app.add_option("motions", a->inputs, "motions to show: AMASS-style .npz (SMPL poses, e.g. a capture's motion.npz) or CMU-skeleton .bvh")
      ->required();
  app.add_option("-o,--out", a->out, "the page to write: one HTML file, self-contained, opens offline")->capture_default_str();
  app.add_option("--reference", a->reference,
                 "a reference motion (e.g. ground truth): drawn in grey, and each motion's joint error against it "
                 "(MPJPE, pelvis-aligned, mm) shown per frame");
  app.add_flag("--overlay", a->overlay, "draw the bodies in one place, see-through (default: side by side)");
  app.add_option("--name", a->names, "the legend's name of each motion, in order (default: the file names)");
  app.add_option("--title", a->title, "the page's title (default: the motions' names)");
  add_body_option(app, a->body);
  return [a] { return run_view(*a); };
}

}  // namespace vmp::cli
