// The brick grid of every level on awkward shapes.

#include "partition/octree_layout.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace svx {
namespace {

TEST(OctreeLayout, DepthCountCoversTheLargestAxis) {
  EXPECT_EQ(OctreeLayout({64, 64, 64}, 2, 32).depth_count(), 1);
  EXPECT_EQ(OctreeLayout({65, 1, 1}, 2, 32).depth_count(), 2);
  EXPECT_EQ(OctreeLayout({256, 256, 256}, 2, 32).depth_count(), 3);
  EXPECT_EQ(OctreeLayout({500, 470, 136}, 2, 32).depth_count(), 4);
  EXPECT_EQ(OctreeLayout({1, 1, 1}, 2, 32).depth_count(), 1);
}

TEST(OctreeLayout, NodeAndCellCountsOnNonMultipleDims) {
  const OctreeLayout l({500, 470, 136}, 2, 32);
  EXPECT_EQ(l.cell_width(3), 2);
  EXPECT_EQ(l.node_width(3), 64);
  EXPECT_EQ(l.node_counts(3), (Index3{8, 8, 3}));
  EXPECT_EQ(l.cell_counts(3), (Index3{250, 235, 68}));
  EXPECT_EQ(l.node_counts(0), (Index3{1, 1, 1}));
  EXPECT_EQ(l.cell_counts(0), (Index3{32, 30, 9}));
  EXPECT_TRUE(l.contains({3, 7, 7, 2}));
  EXPECT_FALSE(l.contains({3, 8, 0, 0}));
  EXPECT_FALSE(l.contains({4, 0, 0, 0}));
  const Box3 last = l.cells_in_volume({3, 7, 7, 2});
  EXPECT_EQ(last.lo, (Index3{224, 224, 64}));
  EXPECT_EQ(last.hi, (Index3{250, 235, 68}));
  EXPECT_EQ(l.voxels_in_volume({3, 7, 7, 2}).hi, (Index3{500, 470, 136}));
}

TEST(OctreeLayout, OneVoxelThinVolumes) {
  const OctreeLayout l({1, 300, 1}, 4, 16);
  EXPECT_EQ(l.depth_count(), 4);  // 64 · 2³ = 512 ≥ 300
  EXPECT_EQ(l.node_counts(l.leaf_depth()), (Index3{1, 5, 1}));
  EXPECT_EQ(l.cell_counts(l.leaf_depth()), (Index3{1, 75, 1}));
}

TEST(OctreeLayout, RejectsEmptyVolumes) {
  EXPECT_THROW(OctreeLayout({0, 5, 5}, 2, 32), InputError);
  EXPECT_THROW(OctreeLayout({5, 5, 5}, 2, 1), InputError);
}

TEST(OctreeLayout, VolumesPastTwoToTheThirtyTwoVoxels) {
  const OctreeLayout l({4096, 4096, 512}, 2, 32);  // 2^33 voxels
  EXPECT_EQ(l.depth_count(), 7);
  EXPECT_EQ(l.node_count(l.leaf_depth()), uint64_t(64) * 64 * 8);
  EXPECT_EQ(l.cell_counts(l.leaf_depth()).product(), int64_t(2048) * 2048 * 256);
}

}  // namespace
}  // namespace svx
