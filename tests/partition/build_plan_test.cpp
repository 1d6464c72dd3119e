// The build plan (partition/build_plan.h) as pure functions on awkward shapes: every node is
// built exactly once (by one rank below the slab depth, by the merge above it), slabs follow
// subtree boundaries, idle ranks own nothing, the memory limit picks the widest tile that fits,
// and the work accounting adds up.

#include "partition/build_plan.h"

#include <gtest/gtest.h>

#include <cmath>

#include <cstdio>
#include <map>
#include <string>
#include <tuple>

#include "core/error.h"

namespace svx {
namespace {

PlanInputs inputs(Index3 dims, int ranks, int n = 2, int m = 2, int s = 8, uint64_t limit = 0) {
  PlanInputs p;
  p.dims = dims;
  p.block_width = n;
  p.overlap = m;
  p.brick_size = s;
  p.ranks = ranks;
  p.memory_limit = limit;
  return p;
}

std::string describe(const PlanInputs& p) {
  return "dims " + std::to_string(p.dims.x) + "x" + std::to_string(p.dims.y) + "x" + std::to_string(p.dims.z) +
         " N" + std::to_string(p.block_width) + " S" + std::to_string(p.brick_size) + " ranks " +
         std::to_string(p.ranks) + " limit " + std::to_string(p.memory_limit);
}

// As the plan's error message writes a size.
std::string fmt_mib(uint64_t bytes) {
  char text[64];
  std::snprintf(text, sizeof text, "%.1f MiB", double(bytes) / 1048576.0);
  return text;
}

using Layers = std::pair<int64_t, int64_t>;
using NodeId = std::tuple<int, int64_t, int64_t, int64_t>;  // depth, z, y, x

// The invariants every plan must satisfy, whatever the shape and rank count.
void check_plan(const PlanInputs& in) {
  SCOPED_TRACE(describe(in));
  const BuildPlan plan(in);
  const OctreeLayout& layout = plan.layout();
  const int k = plan.slab_depth();
  const int leaf = layout.leaf_depth();
  ASSERT_GE(k, 0);
  ASSERT_LE(k, leaf);
  // The slabs are balanced: the heaviest rank (in leaf layers) is within 5 % of a perfect
  // share, or no worse than one leaf layer of granularity allows.
  {
    const int64_t leaf_layers = layout.node_counts(leaf).z;
    int64_t heaviest = 0;
    for (int r = 0; r < in.ranks; ++r) {
      const auto [b, e] = plan.rank_layers(r, leaf);
      heaviest = std::max(heaviest, e - b);
    }
    const double perfect = double(leaf_layers) / in.ranks;
    EXPECT_LE(double(heaviest), std::max(1.05 * perfect, std::ceil(perfect)) + 1e-9)
        << "slab depth " << k << ", heaviest " << heaviest << " of " << leaf_layers << " leaf layers";
  }
  if (in.ranks == 1) {
    EXPECT_EQ(k, 0);
  }

  // Who builds each node: every node of every depth exactly once.
  std::map<NodeId, int> builder;  // -1 = the merge
  auto claim = [&](const WorkUnit& u, int who) {
    EXPECT_GE(u.width(), 1) << to_string(u);
    EXPECT_LE(u.width(), plan.tile_width()) << to_string(u);
    for (int64_t x = u.x_begin; x < u.x_end; ++x) {
      const auto [it, fresh] = builder.emplace(NodeId{u.depth, u.z, u.y, x}, who);
      EXPECT_TRUE(fresh) << to_string(u) << " node x=" << x << " also built by " << it->second;
    }
  };
  uint64_t work = 0;
  for (int d = 0; d <= leaf; ++d) {
    const Index3 nodes = layout.node_counts(d);
    if (d < k) {
      for (const WorkUnit& u : plan.merge_units(d)) {
        EXPECT_EQ(u.depth, d);
        claim(u, -1);
        work += plan.unit_work(u);
      }
      // The merge's layers tile the depth in rank order; each goes to the rank owning its first
      // depth-k layer (the tree reduction), so idle ranks get none.
      int64_t next_merge = 0;
      for (int r = 0; r < in.ranks; ++r) {
        const auto [begin, end] = plan.merge_layers(r, d);
        EXPECT_EQ(begin, next_merge) << "rank " << r << " depth " << d;
        EXPECT_LE(begin, end);
        next_merge = end;
        if (plan.rank_is_idle(r)) {
          EXPECT_EQ(begin, end) << "idle rank " << r << " depth " << d;
        }
        for (int64_t z = begin; z < end; ++z) {
          EXPECT_EQ(plan.layer_owner(k, z << (k - d)), r) << "depth " << d << " z " << z;
        }
      }
      EXPECT_EQ(next_merge, nodes.z) << "depth " << d;
      continue;
    }
    // Ranks' layers tile [0, layers) in rank order; idle ranks own none; layer_owner agrees.
    std::vector<WorkUnit> concatenated;
    int64_t next = 0;
    for (int r = 0; r < in.ranks; ++r) {
      const auto [begin, end] = plan.rank_layers(r, d);
      EXPECT_EQ(begin, next) << "rank " << r << " depth " << d;
      EXPECT_LE(begin, end);
      next = end;
      EXPECT_EQ(plan.rank_is_idle(r), begin == end) << "rank " << r << " depth " << d;
      for (int64_t z = begin; z < end; ++z) EXPECT_EQ(plan.layer_owner(d, z), r) << "depth " << d << " z " << z;
      for (const WorkUnit& u : plan.rank_units(r, d)) {
        EXPECT_EQ(u.depth, d);
        EXPECT_GE(u.z, begin);
        EXPECT_LT(u.z, end);
        claim(u, r);
        work += plan.unit_work(u);
        concatenated.push_back(u);
      }
      // Subtree alignment: the children of a rank's layer belong to the same rank.
      if (d < leaf) {
        for (int64_t z = begin; z < end; ++z) {
          for (int64_t c : {2 * z, 2 * z + 1}) {
            if (c < layout.node_counts(d + 1).z) {
              EXPECT_EQ(plan.layer_owner(d + 1, c), r) << "depth " << d << " z " << z;
            }
          }
        }
      }
    }
    EXPECT_EQ(next, nodes.z) << "depth " << d;
    // The same units as a one-rank build, in the same key order: unit content cannot depend on
    // the rank count.
    EXPECT_EQ(concatenated, plan.merge_units(d)) << "depth " << d;
  }
  for (int d = 0; d <= leaf; ++d) {
    const Index3 n = layout.node_counts(d);
    for (int64_t z = 0; z < n.z; ++z)
      for (int64_t y = 0; y < n.y; ++y)
        for (int64_t x = 0; x < n.x; ++x) {
          const auto it = builder.find(NodeId{d, z, y, x});
          ASSERT_NE(it, builder.end()) << "node d" << d << " z" << z << " y" << y << " x" << x << " built by nobody";
          EXPECT_EQ(it->second == -1, d < k) << "node d" << d << " z" << z << " built by " << it->second;
        }
  }
  EXPECT_EQ(builder.size(), [&] {
    std::size_t total = 0;
    for (int d = 0; d <= leaf; ++d) total += layout.node_count(d);
    return total;
  }());
  EXPECT_EQ(work, plan.total_work());
}

TEST(BuildPlan, InvariantsOnAwkwardShapes) {
  const Index3 shapes[] = {
      {500, 470, 136},  // not multiples of a brick
      {37, 29, 23},     // smaller than two leaf nodes on every axis
      {1, 1, 300},      // one voxel thin in x and y
      {300, 1, 1},      // one voxel thin in y and z: a single z-layer
      {1, 200, 1},
      {1, 1, 1},
      {96, 96, 96},
      {64, 33, 257},
  };
  for (const Index3& dims : shapes) {
    for (int ranks : {1, 2, 3, 4, 5, 7, 16, 64}) {
      for (int n : {2, 4}) check_plan(inputs(dims, ranks, n, 2, 8));
      check_plan(inputs(dims, ranks, 1, 0, 16));  // grid baselines: N = 1, M = 0
    }
  }
}

TEST(BuildPlan, OneRankBuildsEverythingBelowTheRoot) {
  const BuildPlan plan(inputs({500, 470, 136}, 1, 2, 2, 32));
  EXPECT_EQ(plan.slab_depth(), 0);
  EXPECT_EQ(plan.layout().depth_count(), 4);
  EXPECT_FALSE(plan.rank_is_idle(0));
  for (int d = 0; d < 4; ++d) {
    EXPECT_EQ(plan.rank_layers(0, d), Layers(0, plan.layout().node_counts(d).z));
    EXPECT_FALSE(plan.merge_units(d).empty());
  }
  // No limit: one unit per node row.
  EXPECT_EQ(plan.tile_width(), 8);
  EXPECT_EQ(plan.rank_units(0, 3).size(), std::size_t(8 * 3));
}

TEST(BuildPlan, MoreRanksThanSlabsLeavesTheLastRanksIdle) {
  // 64³, S = 8, N = 2: 4 leaf layers, so 6 ranks split at the leaves and ranks 4, 5 are idle.
  const BuildPlan plan(inputs({64, 64, 64}, 6, 2, 2, 8));
  ASSERT_EQ(plan.layout().leaf_depth(), 2);
  EXPECT_EQ(plan.slab_depth(), 2);
  for (int r = 0; r < 4; ++r) {
    EXPECT_FALSE(plan.rank_is_idle(r));
    EXPECT_EQ(plan.rank_layers(r, 2), Layers(r, r + 1));
  }
  for (int r : {4, 5}) {
    EXPECT_TRUE(plan.rank_is_idle(r));
    EXPECT_TRUE(plan.rank_units(r, 2).empty());
    const auto [begin, end] = plan.rank_layers(r, 2);
    EXPECT_EQ(begin, end);
  }
  EXPECT_EQ(plan.layer_owner(2, 3), 3);
  EXPECT_EQ(plan.merge_units(1).size(), 4u);  // 2 × 2 × 2 nodes, rows of 2
  // A single z-layer volume on many ranks: one rank works, all others idle.
  const BuildPlan flat(inputs({300, 40, 1}, 4, 2, 2, 8));
  EXPECT_FALSE(flat.rank_is_idle(0));
  for (int r = 1; r < 4; ++r) EXPECT_TRUE(flat.rank_is_idle(r));
}

TEST(BuildPlan, ThreeRanksOnUnevenLayers) {
  // 96³, S = 8, N = 2: layers per depth 1, 2, 3, 6. Three ranks split at depth 2 (3 layers):
  // one layer each, so six leaf layers, two each.
  const BuildPlan even(inputs({96, 96, 96}, 3, 2, 2, 8));
  EXPECT_EQ(even.slab_depth(), 2);
  EXPECT_EQ(even.rank_layers(2, 3), Layers(4, 6));
  // 64³: layers 1, 2, 4. Three ranks split at depth 2, cut where the cumulative load crosses
  // 1/3 and 2/3 of the 4 leaf layers: 0 | 1–2 | 3.
  const BuildPlan uneven(inputs({64, 64, 64}, 3, 2, 2, 8));
  EXPECT_EQ(uneven.slab_depth(), 2);
  EXPECT_EQ(uneven.rank_layers(0, 2), Layers(0, 1));
  EXPECT_EQ(uneven.rank_layers(1, 2), Layers(1, 3));
  EXPECT_EQ(uneven.rank_layers(2, 2), Layers(3, 4));
  EXPECT_EQ(uneven.layer_owner(2, 3), 2);
  // 200 z at node width 16: 13 leaf layers (the last partial) split at depth 2 (4 layers) as 0 | 1 | 2–3
  // and at the leaves as 0–3 | 4–7 | 8–12.
  const BuildPlan tall(inputs({40, 40, 200}, 3, 2, 2, 8));
  ASSERT_EQ(tall.layout().node_counts(4).z, 13);
  EXPECT_EQ(tall.slab_depth(), 2);
  EXPECT_EQ(tall.rank_layers(2, 4), Layers(8, 13));
  EXPECT_EQ(tall.layer_owner(4, 12), 2);
}

TEST(BuildPlan, HaloCellsForEveryBlockWidthAndOverlap) {
  // An inner grid sample spans 2/N child cells; M samples of overlap reach ⌈2M/N⌉ cells. Only
  // the inner levels' M counts: the leaves read the volume, not a neighbour's cells.
  const int expected[3][3] = {
      // M = 0, 1, 2
      {0, 1, 2},  // N = 2
      {0, 1, 1},  // N = 4
      {0, 2, 4},  // N = 1 (never used with M > 0 by the builds, but the formula holds)
  };
  const int widths[3] = {2, 4, 1};
  for (int i = 0; i < 3; ++i) {
    for (int m = 0; m <= 2; ++m) {
      for (int leaf_m = 0; leaf_m <= 2; ++leaf_m) {
        PlanInputs p = inputs({100, 100, 100}, 2, widths[i], leaf_m, 8);
        p.inner_overlap = m;
        EXPECT_EQ(BuildPlan(p).halo_cells(), expected[i][m]) << "N=" << widths[i] << " inner M=" << m;
      }
    }
  }
}

TEST(BuildPlan, TileWidthIsTheWidestThatFitsTheMemoryLimit) {
  const Index3 dims{2000, 64, 64};  // 63 leaf nodes per row at S = 16, N = 2
  const BuildPlan unlimited(inputs(dims, 1, 2, 2, 16));
  const int leaf = unlimited.layout().leaf_depth();
  const int64_t widest = unlimited.layout().node_counts(leaf).x;
  EXPECT_EQ(unlimited.tile_width(), widest);
  uint64_t one = 0;
  for (int d = 0; d <= leaf; ++d) one = std::max(one, unlimited.unit_memory(d, 1));
  int64_t previous = 0;
  for (uint64_t limit : {one, one + 1, 2 * one, 5 * one, 20 * one, uint64_t(1) << 40}) {
    const BuildPlan plan(inputs(dims, 1, 2, 2, 16, limit));
    const int64_t t = plan.tile_width();
    SCOPED_TRACE("limit " + std::to_string(limit) + " tile " + std::to_string(t));
    EXPECT_GE(t, previous) << "a larger limit never gives narrower tiles";
    previous = t;
    for (int d = 0; d <= leaf; ++d) {
      EXPECT_LE(plan.unit_memory(d, std::min(t, plan.layout().node_counts(d).x)), limit) << "depth " << d;
    }
    if (t < widest) {
      bool one_more_overflows = false;
      for (int d = 0; d <= leaf; ++d) {
        one_more_overflows |= plan.unit_memory(d, std::min(t + 1, plan.layout().node_counts(d).x)) > limit;
      }
      EXPECT_TRUE(one_more_overflows) << "tile width is not the widest that fits";
    }
    // The tile width does not depend on the rank count (it is part of the fingerprint).
    EXPECT_EQ(BuildPlan(inputs(dims, 3, 2, 2, 16, limit)).tile_width(), t);
  }
  EXPECT_EQ(BuildPlan(inputs(dims, 1, 2, 2, 16, one)).tile_width(), 1);
  EXPECT_EQ(BuildPlan(inputs(dims, 1, 2, 2, 16, uint64_t(1) << 40)).tile_width(), widest);
  // Memory grows with the tile.
  EXPECT_LT(unlimited.unit_memory(leaf, 1), unlimited.unit_memory(leaf, 2));
}

TEST(BuildPlan, TooSmallAMemoryLimitIsRefusedWithTheMinimum) {
  const Index3 dims{500, 470, 136};
  const BuildPlan unlimited(inputs(dims, 2, 2, 2, 32));
  uint64_t need = 0;
  for (int d = 0; d <= unlimited.layout().leaf_depth(); ++d) need = std::max(need, unlimited.unit_memory(d, 1));
  try {
    BuildPlan plan(inputs(dims, 2, 2, 2, 32, need - 1));
    FAIL() << "a limit one byte below the minimum was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("memory limit"), std::string::npos) << what;
    EXPECT_NE(what.find("too small"), std::string::npos) << what;
    EXPECT_NE(what.find(fmt_mib(need)), std::string::npos) << what << " (expected the minimum " << fmt_mib(need) << ")";
    EXPECT_NE(what.find("--memory-limit"), std::string::npos) << what;
  }
  EXPECT_NO_THROW(BuildPlan(inputs(dims, 2, 2, 2, 32, need)));
}

TEST(BuildPlan, RefusesZeroRanks) { EXPECT_THROW(BuildPlan(inputs({10, 10, 10}, 0)), InputError); }

TEST(BuildPlan, UnitWorkCountsCellsInsideTheVolume) {
  const BuildPlan plan(inputs({37, 29, 23}, 1, 2, 2, 8));
  // Leaves: 19 × 15 × 12 cells of 2³ samples.
  uint64_t leaf = 0;
  for (const WorkUnit& u : plan.merge_units(plan.layout().leaf_depth())) leaf += plan.unit_work(u);
  EXPECT_EQ(leaf, uint64_t(19 * 15 * 12) * 8);
  EXPECT_EQ(to_string(WorkUnit{3, 12, 4, 0, 8}), "d3-z12-y4-x0-8");
}

}  // namespace
}  // namespace svx
