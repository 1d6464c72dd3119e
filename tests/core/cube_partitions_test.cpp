// The table of plane partitions of a 2 × 2 × 2 block (core/cube_partitions.h): all 51, each
// strictly separated by its normal, none listed twice, and the known families present.

#include "core/cube_partitions.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstdlib>
#include <set>

namespace svx {
namespace {

int projection(const CubePartition& p, int i) {
  return p.normal[0] * (i & 1) + p.normal[1] * ((i >> 1) & 1) + p.normal[2] * ((i >> 2) & 1);
}

TEST(CubePartitions, AllFiftyOneSeparablePartitionsOnceEach) {
  const auto parts = cube_partitions();
  // 104 linearly separable Boolean functions of three variables, less the two constants,
  // halved for complements.
  ASSERT_EQ(parts.size(), 51u);
  std::set<int> masks;
  for (const CubePartition& p : parts) {
    EXPECT_TRUE(p.lower_mask & 1u) << "sample 0 is on the lower side";
    EXPECT_NE(p.lower_mask, 0xFFu);
    EXPECT_TRUE(masks.insert(p.lower_mask).second) << int(p.lower_mask);
    int lower_max = -100, upper_min = 100;
    for (int i = 0; i < 8; ++i) {
      if ((p.lower_mask >> i) & 1u)
        lower_max = std::max(lower_max, projection(p, i));
      else
        upper_min = std::min(upper_min, projection(p, i));
    }
    EXPECT_LT(lower_max, upper_min) << int(p.lower_mask);
  }
  // By the size of the lower side: 8 corners, 12 edges, the corner with two neighbours
  // (24, which only the (2, 1, 1) family cuts), 3 faces and 4 corner tetrahedra
  // (halved: a 4 | 4 cut is listed once, with sample 0 below).
  std::array<int, 9> by_size{};
  for (const CubePartition& p : parts) {
    const int c = std::popcount(unsigned(p.lower_mask));
    ++by_size[std::size_t(std::min(c, 8 - c))];
  }
  EXPECT_EQ(by_size[1], 8);
  EXPECT_EQ(by_size[2], 12);
  EXPECT_EQ(by_size[3], 24);
  EXPECT_EQ(by_size[4], 7);
}

TEST(CubePartitions, OrderIsFixed) {
  const auto a = cube_partitions();
  ASSERT_FALSE(a.empty());
  // The simplest normals first: the first three are the axes.
  EXPECT_EQ(std::abs(a[0].normal[0]) + std::abs(a[0].normal[1]) + std::abs(a[0].normal[2]), 1);
  EXPECT_EQ(std::abs(a[2].normal[0]) + std::abs(a[2].normal[1]) + std::abs(a[2].normal[2]), 1);
}

}  // namespace
}  // namespace svx
