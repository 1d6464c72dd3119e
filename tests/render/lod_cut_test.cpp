// The view-dependent cut of render/lod_cut.h on a real database (a label sphere, 64³, N = 2,
// S = 8: three depths), against counts taken from the database's own node records.

#include "render/lod_cut.h"

#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "db/database_reader.h"
#include "render/summary_store.h"
#include "render/transfer_function.h"
#include "tests/support/render_databases.h"

namespace svx::render {
namespace {

using testing::build_split_db;
using testing::labels_tf;
using testing::sphere_scene;
namespace fs = std::filesystem;

class LodCutTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(testing::temp_dir("lod-cut"));
    db_ = new fs::path(build_split_db(sphere_scene(), *dir_, 2, 2, 8));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete db_;
    delete dir_;
  }

  LodCut cut(const CameraView& cam, const CutSettings& settings, bool visible = true) {
    DatabaseReader reader(*db_);
    SummaryStore summaries(reader);
    const TransferTable table(labels_tf({{1, {1, 1, 1}, visible ? 0.1f : 0.0f}}), 8);
    return select_cut(summaries, reader.header(), cam, table, settings);
  }

  // Non-constant nodes of `depth` in the database.
  static uint64_t brick_nodes(uint32_t depth) {
    DatabaseReader reader(*db_);
    uint64_t n = 0;
    reader.for_each_node([&](const NodeKey& k, const NodeSummary& s) {
      if (k.depth == depth && !(s.flags & NodeSummary::kConstant)) ++n;
    });
    return n;
  }

  static CameraView far_view() {
    return make_camera({-150, -120, 200}, {32, 32, 32}, {0, 0, 1}, 30, 128, 128);
  }

  static fs::path* dir_;
  static fs::path* db_;
};
fs::path* LodCutTest::dir_ = nullptr;
fs::path* LodCutTest::db_ = nullptr;

// SummaryStore::prefetch reads whole depths in one pass; the cut is the same whatever was
// prefetched, and it looks up only the nodes below the prefetched depths. 64³ at N = 2, S = 8:
// 1 + 8 + 64 nodes in depths 0, 1, 2.
TEST_F(LodCutTest, PrefetchedSummariesGiveTheSameCutWithFewerLookups) {
  CutSettings s;
  s.pixel_tolerance = 0.0f;
  const TransferTable table(labels_tf({{1, {1, 1, 1}, 0.1f}}), 8);
  DatabaseReader reader(*db_);
  SummaryStore plain(reader);
  const LodCut expected = select_cut(plain, reader.header(), far_view(), table, s);
  ASSERT_EQ(expected.stats.max_depth, 2);
  const auto keys = [](const LodCut& c) {
    std::vector<std::array<uint32_t, 5>> k;
    for (const CutNode& n : c.nodes) k.push_back({n.kind, n.brick_depth, n.bx, n.by, n.bz});
    return k;
  };
  struct Case {
    uint64_t max_nodes;
    int depth;
  };
  for (const Case c : {Case{0, -1}, Case{8, 0}, Case{9, 1}, Case{72, 1}, Case{73, 2}}) {
    SCOPED_TRACE(c.max_nodes);
    SummaryStore store(reader);
    EXPECT_EQ(store.prefetch(c.max_nodes), c.depth);
    EXPECT_EQ(store.prefetched_depth(), c.depth);
    const uint64_t before = store.reads();
    const LodCut got = select_cut(store, reader.header(), far_view(), table, s);
    EXPECT_EQ(keys(got), keys(expected));
    EXPECT_EQ(got.stats.brick_leaves, expected.stats.brick_leaves);
    // Lookups of the cut itself: none once every depth is in memory.
    if (c.depth == 2) {
      EXPECT_EQ(store.reads(), before);
    } else {
      EXPECT_GT(store.reads(), before);
    }
  }
}

TEST_F(LodCutTest, ZeroToleranceReachesEveryLeafBrick) {
  CutSettings s;
  s.pixel_tolerance = 0.0f;
  const LodCut c = cut(far_view(), s);
  EXPECT_EQ(c.stats.max_depth, 2);
  EXPECT_EQ(c.stats.brick_leaves, brick_nodes(2));
  EXPECT_EQ(c.brick_leaves.size(), c.stats.brick_leaves);
  for (uint32_t i : c.brick_leaves) {
    EXPECT_EQ(c.nodes[i].kind, kBrick);
    EXPECT_EQ(c.nodes[i].brick_depth, 2u);
  }
  EXPECT_FALSE(c.stats.budget_limited);
}

TEST_F(LodCutTest, HugeToleranceKeepsTheRoot) {
  CutSettings s;
  s.pixel_tolerance = 1e9f;
  const LodCut c = cut(far_view(), s);
  EXPECT_EQ(c.stats.max_depth, 0);
  EXPECT_EQ(c.stats.brick_leaves, brick_nodes(0));
  EXPECT_EQ(c.nodes.size(), 1u);
}

TEST_F(LodCutTest, MaxDepthStopsAtTheRequestedLevel) {
  CutSettings s;
  s.pixel_tolerance = 0.0f;
  s.max_depth = 1;
  const LodCut c = cut(far_view(), s);
  EXPECT_EQ(c.stats.max_depth, 1);
  EXPECT_EQ(c.stats.brick_leaves, brick_nodes(1));
  for (uint32_t i : c.brick_leaves) EXPECT_EQ(c.nodes[i].brick_depth, 1u);
}

TEST_F(LodCutTest, FinerToleranceNeverLoadsFewerBricks) {
  uint64_t previous = 0;
  for (float tol : {64.0f, 16.0f, 4.0f, 1.0f, 0.25f}) {
    CutSettings s;
    s.pixel_tolerance = tol;
    const uint64_t n = cut(far_view(), s).stats.brick_leaves;
    EXPECT_GE(n, previous) << "tolerance " << tol;
    previous = n;
  }
}

TEST_F(LodCutTest, BrickBudgetIsNeverExceeded) {
  CutSettings s;
  s.pixel_tolerance = 0.0f;
  s.max_bricks = 3;
  const LodCut c = cut(far_view(), s);
  EXPECT_LE(c.stats.brick_leaves, 3u);
  EXPECT_TRUE(c.stats.budget_limited);
}

TEST_F(LodCutTest, TransparentTransferFunctionLoadsNothing) {
  CutSettings s;
  s.pixel_tolerance = 0.0f;
  const LodCut c = cut(far_view(), s, /*visible=*/false);
  EXPECT_EQ(c.stats.brick_leaves, 0u);
  EXPECT_GT(c.stats.transparent, 0u);
}

TEST_F(LodCutTest, NodesBehindTheCameraAreCulled) {
  CutSettings s;
  s.pixel_tolerance = 0.0f;
  // Standing outside the volume and looking away from it.
  const CameraView away = make_camera({-150, -120, 200}, {-300, -240, 400}, {0, 0, 1}, 30, 64, 64);
  const LodCut c = cut(away, s);
  EXPECT_EQ(c.stats.brick_leaves, 0u);
  EXPECT_GT(c.stats.culled, 0u);
  CutSettings no_cull = s;
  no_cull.frustum_cull = false;
  EXPECT_EQ(cut(away, no_cull).stats.brick_leaves, brick_nodes(2));
}

}  // namespace
}  // namespace svx::render
