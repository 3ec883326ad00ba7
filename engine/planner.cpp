// SPDX-License-Identifier: MIT
#include "engine/planner.h"

#include <algorithm>
#include <numeric>

#include "engine/error.h"

namespace engine {

// Offline greedy-by-size placement: tensors (after merging in-place chains into one block with the
// union of their lifetimes) are placed largest first, each at the lowest offset where it fits among
// the already placed blocks that are alive at the same time (best-fit over the gaps). Unlike a
// first-come allocator this cannot strand a small early tensor below a large later one, which is what
// keeps a chain's peak at its largest neighbouring pair.
MemoryPlan plan_memory(const std::vector<Lifetime>& t, uint64_t alignment) {
  if (alignment == 0 || (alignment & (alignment - 1))) VMP_FAIL("plan_memory: alignment must be a power of two");
  MemoryPlan plan;
  const size_t n = t.size();
  plan.offsets.assign(n, 0);
  auto aligned = [&](uint64_t b) { return (b + alignment - 1) & ~(alignment - 1); };
  for (const Lifetime& l : t) {
    if (l.first > l.last) VMP_FAIL("plan_memory: a lifetime ends before it starts");
    plan.total += aligned(l.bytes);
  }

  // In-place chains: a tensor joins the block of the input it overwrites when that input dies at the
  // very step the tensor is written (and nothing else took it over already).
  std::vector<size_t> block(n);
  std::iota(block.begin(), block.end(), 0);
  std::vector<bool> taken(n, false);
  for (size_t i = 0; i < n; ++i) {
    const int src = t[i].in_place_of;
    if (src < 0 || size_t(src) >= n || size_t(src) == i) continue;
    if (t[src].last != t[i].first || t[src].first >= t[i].first || taken[src]) continue;
    taken[src] = true;
    block[i] = block[src];
    ++plan.in_place;
  }
  struct Block {
    uint32_t first = ~0u, last = 0;
    uint64_t bytes = 0, offset = 0;
    bool used = false;
  };
  std::vector<Block> blocks(n);
  for (size_t i = 0; i < n; ++i) {
    Block& b = blocks[block[i]];
    b.used = true;
    b.first = std::min(b.first, t[i].first);
    b.last = std::max(b.last, t[i].last);
    b.bytes = std::max(b.bytes, aligned(t[i].bytes));
  }
  std::vector<size_t> order;
  for (size_t i = 0; i < n; ++i)
    if (blocks[i].used) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return blocks[a].bytes > blocks[b].bytes; });

  std::vector<size_t> placed;
  for (size_t bi : order) {
    Block& b = blocks[bi];
    std::vector<std::pair<uint64_t, uint64_t>> busy;  // [offset, end) of placed blocks alive with b
    for (size_t pi : placed) {
      const Block& p = blocks[pi];
      if (p.first <= b.last && b.first <= p.last) busy.push_back({p.offset, p.offset + p.bytes});
    }
    std::sort(busy.begin(), busy.end());
    uint64_t best = ~uint64_t(0), best_gap = ~uint64_t(0), cursor = 0;
    for (const auto& r : busy) {
      if (r.first > cursor && r.first - cursor >= b.bytes && r.first - cursor < best_gap) {
        best = cursor;
        best_gap = r.first - cursor;
      }
      cursor = std::max(cursor, r.second);
    }
    b.offset = best != ~uint64_t(0) ? best : cursor;
    plan.peak = std::max(plan.peak, b.offset + b.bytes);
    placed.push_back(bi);
  }
  for (size_t i = 0; i < n; ++i) plan.offsets[i] = blocks[block[i]].offset;
  return plan;
}

}  // namespace engine
