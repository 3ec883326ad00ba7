// SPDX-License-Identifier: MIT
// Static memory planning: each tensor lives from the step that writes it to the last step that reads
// it; offsets in one arena are chosen best-fit as steps go, freed blocks are reused and merged.
#pragma once
#include <cstdint>
#include <vector>

namespace engine {

struct Lifetime {
  uint32_t first = 0, last = 0;  // steps (inclusive); first <= last
  uint64_t bytes = 0;
  int in_place_of = -1;          // may take over this earlier tensor's bytes when that one dies at `first`
};

struct MemoryPlan {
  std::vector<uint64_t> offsets;  // per tensor
  uint64_t peak = 0;              // arena size needed
  uint64_t total = 0;             // sum of all sizes, what a planner-less executor would allocate
  uint32_t in_place = 0;          // how many tensors reused their input's bytes
};

MemoryPlan plan_memory(const std::vector<Lifetime>& tensors, uint64_t alignment);

}  // namespace engine
