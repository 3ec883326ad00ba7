// SPDX-License-Identifier: MIT
#include "engine/planner.h"

#include <algorithm>
#include <iterator>
#include <map>

#include "engine/error.h"

namespace engine {

MemoryPlan plan_memory(const std::vector<Lifetime>& t, uint64_t alignment) {
  if (alignment == 0 || (alignment & (alignment - 1))) VMP_FAIL("plan_memory: alignment must be a power of two");
  MemoryPlan plan;
  plan.offsets.assign(t.size(), 0);
  auto aligned = [&](uint64_t b) { return (b + alignment - 1) & ~(alignment - 1); };
  uint32_t steps = 0;
  for (const Lifetime& l : t) {
    if (l.first > l.last) VMP_FAIL("plan_memory: a lifetime ends before it starts");
    steps = std::max(steps, l.last + 1);
    plan.total += aligned(l.bytes);
  }
  std::vector<std::vector<size_t>> born(steps), dying(steps);
  for (size_t i = 0; i < t.size(); ++i) {
    born[t[i].first].push_back(i);
    dying[t[i].last].push_back(i);
  }
  std::map<uint64_t, uint64_t> free_blocks;  // offset -> size, merged with neighbours
  std::vector<uint64_t> size(t.size());
  std::vector<bool> taken_over(t.size(), false);
  uint64_t end = 0;
  auto release = [&](uint64_t off, uint64_t sz) {
    auto it = free_blocks.emplace(off, sz).first;
    if (it != free_blocks.begin()) {
      auto prev = std::prev(it);
      if (prev->first + prev->second == it->first) {
        prev->second += it->second;
        free_blocks.erase(it);
        it = prev;
      }
    }
    auto next = std::next(it);
    if (next != free_blocks.end() && it->first + it->second == next->first) {
      it->second += next->second;
      free_blocks.erase(next);
    }
    if (it->first + it->second == end) {  // the arena's tail: shrink instead of keeping a free block
      end = it->first;
      free_blocks.erase(it);
    }
  };
  for (uint32_t s = 0; s < steps; ++s) {
    for (size_t i : born[s]) {
      size[i] = aligned(t[i].bytes);
      const int src = t[i].in_place_of;
      // In place: the source dies at this very step and is at least as large.
      if (src >= 0 && size_t(src) < t.size() && t[src].last == s && t[src].first < s && !taken_over[src] &&
          size[src] >= size[i]) {
        plan.offsets[i] = plan.offsets[src];
        taken_over[src] = true;
        ++plan.in_place;
        if (size[src] > size[i]) release(plan.offsets[src] + size[i], size[src] - size[i]);
        continue;
      }
      auto best = free_blocks.end();
      for (auto it = free_blocks.begin(); it != free_blocks.end(); ++it)
        if (it->second >= size[i] && (best == free_blocks.end() || it->second < best->second)) best = it;
      if (best != free_blocks.end()) {
        plan.offsets[i] = best->first;
        const uint64_t rest = best->second - size[i], at = best->first + size[i];
        free_blocks.erase(best);
        if (rest) free_blocks.emplace(at, rest);
      } else {
        plan.offsets[i] = end;
        end += size[i];
      }
      plan.peak = std::max(plan.peak, end);
    }
    // Tensors whose last use is this step are free for the next one (an output written at this step
    // must not land on an input read at this step, so release only after allocating).
    for (size_t i : dying[s])
      if (!taken_over[i]) release(plan.offsets[i], size[i]);
  }
  return plan;
}

}  // namespace engine
