// The build plan (partition/build_plan.h) as pure functions on awkward shapes: every node is in
// exactly one unit, units come in key order, the memory limit picks the widest tile that fits,
// sizes beyond the limits are refused, and the work accounting adds up.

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

PlanInputs inputs(Index3 dims, int n = 2, int m = 2, int s = 8, uint64_t limit = 0) {
  PlanInputs p;
  p.dims = dims;
  p.block_width = n;
  p.overlap = m;
  p.brick_size = s;
  p.memory_limit = limit;
  return p;
}

std::string describe(const PlanInputs& p) {
  return "dims " + std::to_string(p.dims.x) + "x" + std::to_string(p.dims.y) + "x" +
         std::to_string(p.dims.z) + " N" + std::to_string(p.block_width) + " S" +
         std::to_string(p.brick_size) + " limit " + std::to_string(p.memory_limit);
}

// As the plan's error message writes a size.
std::string fmt_mib(uint64_t bytes) {
  char text[64];
  std::snprintf(text, sizeof text, "%.1f MiB", double(bytes) / 1048576.0);
  return text;
}

using NodeId = std::tuple<int, int64_t, int64_t, int64_t>;  // depth, z, y, x

// The invariants every plan must satisfy, whatever the shape.
void check_plan(const PlanInputs& in) {
  SCOPED_TRACE(describe(in));
  const BuildPlan plan(in);
  const OctreeLayout& layout = plan.layout();
  const int leaf = layout.leaf_depth();
  // Every node of every depth in exactly one unit; units in key order (z, y, x).
  std::map<NodeId, int> seen;
  uint64_t work = 0;
  for (int d = 0; d <= leaf; ++d) {
    const std::vector<WorkUnit> units = plan.units(d);
    EXPECT_EQ(units, plan.units(d, 0, layout.node_counts(d).z)) << "depth " << d;
    for (std::size_t i = 0; i < units.size(); ++i) {
      const WorkUnit& u = units[i];
      EXPECT_EQ(u.depth, d);
      EXPECT_GE(u.width(), 1) << to_string(u);
      EXPECT_LE(u.width(), plan.tile_width()) << to_string(u);
      if (i > 0) {
        const WorkUnit& p = units[i - 1];
        EXPECT_LT(std::tuple(p.z, p.y, p.x_begin), std::tuple(u.z, u.y, u.x_begin)) << to_string(u);
      }
      for (int64_t x = u.x_begin; x < u.x_end; ++x) {
        const auto [it, fresh] = seen.emplace(NodeId{u.depth, u.z, u.y, x}, 1);
        EXPECT_TRUE(fresh) << to_string(u) << " node x=" << x << " in two units";
      }
      work += plan.unit_work(u);
    }
  }
  std::size_t total = 0;
  for (int d = 0; d <= leaf; ++d) total += layout.node_count(d);
  EXPECT_EQ(seen.size(), total) << "a node in no unit";
  EXPECT_EQ(work, plan.total_work());
}

TEST(BuildPlan, InvariantsOnAwkwardShapes) {
  const Index3 shapes[] = {
      {500, 470, 136},  // not multiples of a brick
      {37, 29, 23},     // smaller than two leaf nodes on every axis
      {1, 1, 300},      // one voxel thin in x and y
      {300, 1, 1},      // one voxel thin in y and z: a single z-layer
      {1, 200, 1},     {1, 1, 1}, {96, 96, 96}, {64, 33, 257},
  };
  for (const Index3& dims : shapes) {
    for (int n : {2, 4}) check_plan(inputs(dims, n, 2, 8));
    check_plan(inputs(dims, 1, 0, 16));  // grid baselines: N = 1, M = 0
  }
}

TEST(BuildPlan, UnitsAreRowsOfNodes) {
  const BuildPlan plan(inputs({500, 470, 136}, 2, 2, 32));
  EXPECT_EQ(plan.layout().depth_count(), 4);
  for (int d = 0; d < 4; ++d) EXPECT_FALSE(plan.units(d).empty());
  // No limit: one unit per node row.
  EXPECT_EQ(plan.tile_width(), 8);
  EXPECT_EQ(plan.units(3).size(), std::size_t(8 * 3));
  EXPECT_EQ(plan.units(3, 1, 2).size(), std::size_t(8));
}

TEST(BuildPlan, SizesBeyondTheLimitsAreRefusedNamingThem) {
  for (const Index3 dims : {Index3{int64_t(1) << 31, 1, 1}, Index3{1, 1, int64_t(1) << 40}}) {
    try {
      BuildPlan plan(inputs(dims, 2, 2, 32));
      FAIL() << "accepted " << dims.x << "x" << dims.y << "x" << dims.z;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("2147483647"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(BuildPlan(inputs({1, 0, 1}, 2, 2, 32)), InputError);
  EXPECT_NO_THROW(BuildPlan(inputs({(int64_t(1) << 31) - 1, 1, 1}, 2, 2, 32)));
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
        PlanInputs p = inputs({100, 100, 100}, widths[i], leaf_m, 8);
        p.inner_overlap = m;
        EXPECT_EQ(BuildPlan(p).halo_cells(), expected[i][m])
            << "N=" << widths[i] << " inner M=" << m;
      }
    }
  }
}

TEST(BuildPlan, TileWidthIsTheWidestThatFitsTheMemoryLimit) {
  const Index3 dims{2000, 64, 64};  // 63 leaf nodes per row at S = 16, N = 2
  const BuildPlan unlimited(inputs(dims, 2, 2, 16));
  const int leaf = unlimited.layout().leaf_depth();
  const int64_t widest = unlimited.layout().node_counts(leaf).x;
  EXPECT_EQ(unlimited.tile_width(), widest);
  uint64_t one = 0;
  for (int d = 0; d <= leaf; ++d) one = std::max(one, unlimited.unit_memory(d, 1));
  int64_t previous = 0;
  for (uint64_t limit : {one, one + 1, 2 * one, 5 * one, 20 * one, uint64_t(1) << 40}) {
    const BuildPlan plan(inputs(dims, 2, 2, 16, limit));
    const int64_t t = plan.tile_width();
    SCOPED_TRACE("limit " + std::to_string(limit) + " tile " + std::to_string(t));
    EXPECT_GE(t, previous) << "a larger limit never gives narrower tiles";
    previous = t;
    for (int d = 0; d <= leaf; ++d) {
      EXPECT_LE(plan.unit_memory(d, std::min(t, plan.layout().node_counts(d).x)), limit)
          << "depth " << d;
    }
    if (t < widest) {
      bool one_more_overflows = false;
      for (int d = 0; d <= leaf; ++d) {
        one_more_overflows |=
            plan.unit_memory(d, std::min(t + 1, plan.layout().node_counts(d).x)) > limit;
      }
      EXPECT_TRUE(one_more_overflows) << "tile width is not the widest that fits";
    }
  }
  EXPECT_EQ(BuildPlan(inputs(dims, 2, 2, 16, one)).tile_width(), 1);
  EXPECT_EQ(BuildPlan(inputs(dims, 2, 2, 16, uint64_t(1) << 40)).tile_width(), widest);
  // Memory grows with the tile.
  EXPECT_LT(unlimited.unit_memory(leaf, 1), unlimited.unit_memory(leaf, 2));
}

TEST(BuildPlan, TooSmallAMemoryLimitIsRefusedWithTheMinimum) {
  const Index3 dims{500, 470, 136};
  const BuildPlan unlimited(inputs(dims, 2, 2, 32));
  uint64_t need = 0;
  for (int d = 0; d <= unlimited.layout().leaf_depth(); ++d)
    need = std::max(need, unlimited.unit_memory(d, 1));
  try {
    BuildPlan plan(inputs(dims, 2, 2, 32, need - 1));
    FAIL() << "a limit one byte below the minimum was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("memory limit"), std::string::npos) << what;
    EXPECT_NE(what.find("too small"), std::string::npos) << what;
    EXPECT_NE(what.find(fmt_mib(need)), std::string::npos)
        << what << " (expected the minimum " << fmt_mib(need) << ")";
    EXPECT_NE(what.find("--memory-limit"), std::string::npos) << what;
  }
  EXPECT_NO_THROW(BuildPlan(inputs(dims, 2, 2, 32, need)));
}

TEST(BuildPlan, UnitWorkCountsCellsInsideTheVolume) {
  const BuildPlan plan(inputs({37, 29, 23}, 2, 2, 8));
  // Leaves: 19 × 15 × 12 cells of 2³ samples.
  uint64_t leaf = 0;
  for (const WorkUnit& u : plan.units(plan.layout().leaf_depth())) leaf += plan.unit_work(u);
  EXPECT_EQ(leaf, uint64_t(19 * 15 * 12) * 8);
  EXPECT_EQ(to_string(WorkUnit{3, 12, 4, 0, 8}), "d3-z12-y4-x0-8");
}

}  // namespace
}  // namespace svx
