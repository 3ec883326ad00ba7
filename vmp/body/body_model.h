// SPDX-License-Identifier: MIT
// SMPL-format body models (docs/MODEL.md §1.1): v_template, shapedirs, posedirs, J_regressor,
// weights, the kinematic tree (kintree_table [2, 24] with the root's parent stored as 4294967295, or
// parents [24] with -1) and faces, read from a safetensors or .npz file and checked array by array.
#pragma once
#include <string>
#include <vector>

#include "kernels/smpl_arrays.h"

namespace vmp {

struct BodyModel {
  kernels::SmplArrays arrays;
  std::vector<uint32_t> faces;  // [F, 3], may be empty
  std::string source;
};

// Throws engine::Error naming the file and the array: a missing array, a wrong shape, parents not
// topologically ordered, a weights row that does not sum to 1, NaN or Inf anywhere.
BodyModel load_body_model(const std::string& path);
// The same from an .npz archive already in memory (the npz fuzzer's entry); `what` names it in errors.
class NpzFile;
BodyModel body_model_from_npz(const NpzFile& f, const std::string& what);
void validate(const BodyModel& body);

}  // namespace vmp
