// SPDX-License-Identifier: MIT
// Capturing a corpus of videos with many independent workers (`vmp capture --manifest`): what the
// manifest lists, which entries a worker takes (--shard I/N, or a Slurm array task's index), the
// output folder each video gets, and whether a video's outputs are already complete. Workers share
// nothing but the output folder: each video's outputs are written atomically, so a complete set
// means a finished video, and a rerun skips exactly those.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace vmp {

// A manifest file (one video path per line; blank lines and lines starting with '#' ignored; relative
// paths are relative to the manifest's folder) or a folder (its video files, by name: .mp4 .avi .mov
// .mkv .webm .m4v .mpg .mpeg). Paths are returned as listed (relative ones joined to the manifest's
// folder), in manifest order or sorted by name. Throws engine::Error naming the manifest when it
// cannot be read, lists nothing, or lists a path twice.
std::vector<std::string> read_manifest(const std::string& manifest);

struct Shard {
  uint32_t index = 0, count = 1;  // this worker takes entries index, index + count, index + 2 count, ...
};
// "I/N" with 0 <= I < N; throws engine::Error explaining the form otherwise.
Shard parse_shard(const std::string& text);
// The shard a Slurm array task is: SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN of
// SLURM_ARRAY_TASK_COUNT; the whole manifest (0/1) outside an array job. Throws engine::Error when the
// variables are there but do not make a shard (an array with a step, e.g. --array=0-6:2).
Shard shard_from_environment();
// The manifest indices shard `s` takes out of n.
std::vector<size_t> shard_entries(size_t n, const Shard& s);

// The output folder's name for a manifest entry: the file's stem (characters other than letters,
// digits, '-', '_' and '.' replaced by '_') and 8 hex digits of a hash of the path as listed, so two
// clips with one name in different folders never share a folder, and the name is the same on every
// worker and every rerun.
std::string output_folder_name(const std::string& entry);

// The files a captured video's folder always holds, in the order capture writes them (motion.npz,
// motion.json, motion.bvh).
const std::vector<std::string>& capture_output_files();
// True when every one of them, and every file named in `optional` (outputs asked for, such as an
// overlay or motion.glb), is in `dir`.
bool capture_outputs_complete(const std::string& dir, const std::vector<std::string>& optional = {});

}  // namespace vmp
