// The vertex map's candidates (runtime/src/connectivity/vertex_map_prediction.h) against their
// definitions written out plainly. Version 6: the frontier of the walk (below). Version 5: for
// d = 1 .. kMapMaxDistance, every reference + d, then every reference - d, skipping indices out
// of range, used, or offered before. The decoder's scan skips
// the indices other references offered first by arithmetic on their gaps; this checks that
// arithmetic on random reference sets (repeats, neighbours one or two apart, the range's ends).
#include "connectivity/vertex_map_prediction.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <vector>

namespace coddyac::connectivity {
namespace {

// The candidates in order, by the definition.
std::vector<uint32_t> candidates_by_definition(const std::vector<uint32_t>& references, const std::vector<bool>& used) {
  const int64_t n = int64_t(used.size());
  std::vector<uint32_t> out;
  std::set<int64_t> offered;
  for (int64_t d = 1; d <= int64_t(kMapMaxDistance); ++d) {
    for (int64_t sign : {1, -1}) {
      for (uint32_t r : references) {
        const int64_t c = int64_t(r) + sign * d;
        if (c < 0 || c >= n || used[size_t(c)] || !offered.insert(c).second) continue;
        out.push_back(uint32_t(c));
      }
    }
  }
  return out;
}

TEST(VertexMapPrediction, CandidatesFollowTheirDefinition) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 3000; ++trial) {
    const uint32_t n = 1 + rng() % (trial % 3 == 0 ? 12 : 300);
    std::vector<bool> used(n, false);
    MapCandidates candidates(n);
    // References are used indices, clustered so that their runs meet.
    const uint32_t reference_count = 1 + rng() % kMapMaxReferences;
    const uint32_t centre = rng() % n;
    std::vector<uint32_t> references;
    for (uint32_t i = 0; i < reference_count; ++i) {
      const int64_t spread = 1 + rng() % 40;
      const int64_t r = std::clamp<int64_t>(int64_t(centre) + int64_t(rng() % (2 * spread + 1)) - spread, 0, n - 1);
      references.push_back(uint32_t(r));
    }
    const double density = double(rng() % 100) / 100.0;
    for (uint32_t i = 0; i < n; ++i) {
      const bool reference = std::find(references.begin(), references.end(), i) != references.end();
      if (reference || std::uniform_real_distribution<double>(0, 1)(rng) < density) {
        used[i] = true;
        candidates.use(i);
      }
    }
    const std::vector<uint32_t> expected = candidates_by_definition(references, used);
    for (uint32_t rank = 0; rank < expected.size(); ++rank) {
      ASSERT_EQ(candidates.at_rank(references.data(), reference_count, rank), expected[rank]) << "trial " << trial;
      ASSERT_EQ(candidates.rank_of(references.data(), reference_count, expected[rank]), rank) << "trial " << trial;
    }
    EXPECT_EQ(candidates.at_rank(references.data(), reference_count, uint32_t(expected.size())), MapCandidates::kNone);
    for (uint32_t i = 0; i < n; ++i) {
      if (!used[i] && std::find(expected.begin(), expected.end(), i) == expected.end()) {
        EXPECT_EQ(candidates.rank_of(references.data(), reference_count, i), MapCandidates::kNone);
      }
    }
  }
}

// Each vertex keeps its first kMapMaxNeighbours distinct lower-numbered neighbours, in the order
// the triangles meet them.
TEST(VertexMapPrediction, EarlierNeighboursAreTheFirstLowerOnes) {
  // A fan around vertex 7 (rim 0..6, closed), then vertex 8 joined to 7 and 6.
  std::vector<uint32_t> triangles;
  for (uint32_t i = 0; i < 7; ++i) triangles.insert(triangles.end(), {7, i, (i + 1) % 7});
  triangles.insert(triangles.end(), {8, 7, 6});
  const EarlierNeighbours neighbours(triangles, 9);
  const std::span<const uint32_t> centre = neighbours.of(7);
  ASSERT_EQ(centre.size(), kMapMaxNeighbours);
  for (uint32_t i = 0; i < kMapMaxNeighbours; ++i) EXPECT_EQ(centre[i], i);
  EXPECT_EQ(neighbours.of(0).size(), 0u);
  ASSERT_EQ(neighbours.of(6).size(), 2u);  // 5 and 0 (the fan's last triangle closes the rim)
  EXPECT_EQ(neighbours.of(6)[0], 5u);
  EXPECT_EQ(neighbours.of(6)[1], 0u);
  ASSERT_EQ(neighbours.of(8).size(), 2u);
  EXPECT_EQ(neighbours.of(8)[0], 6u);
  EXPECT_EQ(neighbours.of(8)[1], 7u);
}

// The version 6 frontier by its definition: the unused vertices with a used neighbour, the most
// recently reached first (the step whose use() last met them), then more used neighbours first,
// then lower ids.
std::vector<uint32_t> frontier_by_definition(const std::vector<std::set<uint32_t>>& neighbours,
                                             const std::vector<uint32_t>& used_order) {
  const uint32_t n = uint32_t(neighbours.size());
  std::vector<int64_t> reached(n, -1);
  std::vector<uint32_t> touches(n, 0);
  std::vector<bool> used(n, false);
  for (size_t step = 0; step < used_order.size(); ++step) {
    const uint32_t v = used_order[step];
    used[v] = true;
    for (uint32_t w : neighbours[v]) {
      if (used[w]) continue;
      reached[w] = int64_t(step);
      ++touches[w];
    }
  }
  std::vector<uint32_t> frontier;
  for (uint32_t v = 0; v < n; ++v)
    if (!used[v] && reached[v] >= 0) frontier.push_back(v);
  std::sort(frontier.begin(), frontier.end(), [&](uint32_t a, uint32_t b) {
    if (reached[a] != reached[b]) return reached[a] > reached[b];
    if (touches[a] != touches[b]) return touches[a] > touches[b];
    return a < b;
  });
  return frontier;
}

TEST(VertexMapPrediction, FrontierFollowsItsDefinition) {
  // Random triangle soups (repeated triangles, high valences, several components) walked in a
  // random order that often follows the frontier, as input orders do.
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const uint32_t n = 3 + rng() % 60;
    const uint32_t triangle_count = 1 + rng() % (2 * n);
    std::vector<uint32_t> triangles;
    std::vector<std::set<uint32_t>> neighbours(n);
    for (uint32_t t = 0; t < triangle_count; ++t) {
      uint32_t v[3];
      v[0] = rng() % n;
      do v[1] = rng() % n; while (v[1] == v[0]);
      do v[2] = rng() % n; while (v[2] == v[0] || v[2] == v[1]);
      for (int k = 0; k < 3; ++k) {
        triangles.push_back(v[k]);
        neighbours[v[k]].insert(v[(k + 1) % 3]);
        neighbours[v[k]].insert(v[(k + 2) % 3]);
      }
    }
    FrontierWalk walk(triangles, n);
    std::vector<uint32_t> used_order;
    std::vector<bool> used(n, false);
    for (uint32_t step = 0; step < n; ++step) {
      const std::vector<uint32_t> expected = frontier_by_definition(neighbours, used_order);
      for (uint32_t rank = 0; rank < expected.size() && rank < kMapMaxRank; ++rank) {
        ASSERT_EQ(walk.at_rank(rank), expected[rank]) << "trial " << trial << " step " << step;
        ASSERT_EQ(walk.rank_of(expected[rank]), rank) << "trial " << trial << " step " << step;
      }
      if (expected.size() < kMapMaxRank) {
        EXPECT_EQ(walk.at_rank(uint32_t(expected.size())), FrontierWalk::kNone);
      }
      for (uint32_t v = 0; v < n; ++v) {
        EXPECT_EQ(walk.used(v), bool(used[v]));
        const bool in_frontier = std::find(expected.begin(), expected.end(), v) != expected.end();
        if (!in_frontier) {
          EXPECT_EQ(walk.rank_of(v), FrontierWalk::kNone);
        }
      }
      // Next: mostly a frontier vertex of small rank, sometimes any unused one.
      uint32_t next;
      if (!expected.empty() && rng() % 4 != 0) {
        next = expected[std::min<size_t>(rng() % 3, expected.size() - 1)];
      } else {
        do next = rng() % n; while (used[next]);
      }
      walk.use(next);
      used[next] = true;
      used_order.push_back(next);
    }
  }
}

TEST(VertexMapPrediction, FrontierRanksAreBounded) {
  // A fan whose hub reaches every rim vertex at once: ranks from kMapMaxRank on are refused, so
  // no stream can make the decoder walk further along the list.
  const uint32_t rim = kMapMaxRank + 50;
  std::vector<uint32_t> triangles;
  for (uint32_t i = 0; i < rim; ++i) triangles.insert(triangles.end(), {0, 1 + i, 1 + (i + 1) % rim});
  FrontierWalk walk(triangles, rim + 1);
  walk.use(0);
  EXPECT_EQ(walk.at_rank(0), 1u);  // all reached together, one used neighbour each: by id
  EXPECT_EQ(walk.at_rank(kMapMaxRank - 1), kMapMaxRank);
  EXPECT_EQ(walk.at_rank(kMapMaxRank), FrontierWalk::kNone);
  EXPECT_EQ(walk.rank_of(kMapMaxRank + 1), FrontierWalk::kNone);
  EXPECT_EQ(walk.rank_of(kMapMaxRank), kMapMaxRank - 1);
}

}  // namespace
}  // namespace coddyac::connectivity
