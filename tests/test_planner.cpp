// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <random>

#include "engine/planner.h"

namespace {

using engine::Lifetime;

// Brute force: no two tensors alive at the same step may share a byte.
void expect_no_overlap(const std::vector<Lifetime>& t, const engine::MemoryPlan& p, uint64_t align) {
  ASSERT_EQ(p.offsets.size(), t.size());
  for (size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(p.offsets[i] % align, 0u);
    EXPECT_LE(p.offsets[i] + t[i].bytes, p.peak) << "tensor " << i << " lies past the arena";
    for (size_t j = i + 1; j < t.size(); ++j) {
      const bool live_together = t[i].first <= t[j].last && t[j].first <= t[i].last;
      if (!live_together) continue;
      // A tensor written in place of one that dies at its first step shares bytes by design.
      const bool in_place = (t[j].in_place_of == int(i) && t[i].last == t[j].first) ||
                            (t[i].in_place_of == int(j) && t[j].last == t[i].first);
      const bool disjoint = p.offsets[i] + t[i].bytes <= p.offsets[j] || p.offsets[j] + t[j].bytes <= p.offsets[i];
      if (!in_place) {
        EXPECT_TRUE(disjoint) << "tensors " << i << " [" << t[i].first << "," << t[i].last << "] and " << j << " ["
                              << t[j].first << "," << t[j].last << "] overlap at offsets " << p.offsets[i] << " and "
                              << p.offsets[j];
      }
    }
  }
}

TEST(Planner, RandomDagsNeverOverlapLiveTensors) {
  std::mt19937 rng(1234);
  for (int g = 0; g < 400; ++g) {
    const uint32_t steps = 1 + rng() % 40;
    std::vector<Lifetime> t;
    for (uint32_t s = 0; s < steps; ++s) {
      const uint32_t outs = 1 + rng() % 2;
      for (uint32_t o = 0; o < outs; ++o) {
        Lifetime l;
        l.first = s;
        l.last = s + rng() % (steps - s);
        l.bytes = 1 + rng() % 5000;
        // Sometimes ask to reuse a tensor that dies right here.
        if (rng() % 3 == 0)
          for (size_t k = 0; k < t.size(); ++k)
            if (t[k].last == s && t[k].first < s) {
              l.in_place_of = int(k);
              break;
            }
        t.push_back(l);
      }
    }
    const uint64_t align = 256;
    engine::MemoryPlan p = engine::plan_memory(t, align);
    expect_no_overlap(t, p, align);
    EXPECT_LE(p.peak, p.total);
    if (HasFailure()) {
      ADD_FAILURE() << "graph " << g;
      return;
    }
  }
}

TEST(Planner, ChainPeakIsTheLargestNeighbourPairNotTheSum) {
  // a -> b -> c -> d -> e: each step reads the previous tensor and writes the next.
  const uint64_t sizes[] = {1000, 5000, 3000, 4000, 1024};
  std::vector<Lifetime> t;
  for (uint32_t i = 0; i < 5; ++i) t.push_back(Lifetime{i, i + 1 < 5 ? i + 1 : i, sizes[i], -1});
  engine::MemoryPlan p = engine::plan_memory(t, 256);
  expect_no_overlap(t, p, 256);
  auto al = [](uint64_t b) { return (b + 255) / 256 * 256; };
  uint64_t best_pair = 0;
  for (int i = 0; i + 1 < 5; ++i) best_pair = std::max(best_pair, al(sizes[i]) + al(sizes[i + 1]));
  EXPECT_EQ(p.peak, best_pair);
  EXPECT_EQ(p.total, al(1000) + al(5000) + al(3000) + al(4000) + al(1024));
}

TEST(Planner, InPlaceReusesTheDyingInput) {
  std::vector<Lifetime> t = {{0, 1, 4096, -1}, {1, 2, 4096, 0}, {2, 2, 4096, 1}};
  engine::MemoryPlan p = engine::plan_memory(t, 256);
  EXPECT_EQ(p.in_place, 2u);
  EXPECT_EQ(p.offsets[0], p.offsets[1]);
  EXPECT_EQ(p.peak, 4096u);
}

}  // namespace
