// The byte runs of a chunk a box needs (io/chunk_runs.h): exactly the box's bytes, in order,
// contiguous rows merged, checked against every byte of small chunks.
#include "io/chunk_runs.h"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

namespace svx {
namespace {

TEST(ChunkRuns, MergeRowsThatFollowInTheChunk) {
  const Index3 chunk{8, 4, 3};
  // Part of the rows: one run per row.
  EXPECT_EQ(chunk_byte_runs(chunk, Box3{{1, 1, 0}, {3, 3, 1}}, 2),
            (std::vector<ByteRun>{{(8 + 1) * 2, 4}, {(16 + 1) * 2, 4}}));
  // Full x: one run per z-plane.
  EXPECT_EQ(chunk_byte_runs(chunk, Box3{{0, 1, 1}, {8, 3, 3}}, 1),
            (std::vector<ByteRun>{{32 + 8, 16}, {64 + 8, 16}}));
  // Full x and y: one run.
  EXPECT_EQ(chunk_byte_runs(chunk, Box3{{0, 0, 1}, {8, 4, 3}}, 4),
            (std::vector<ByteRun>{{32 * 4, 64 * 4}}));
  // The last row of one plane and the first of the next are contiguous too.
  EXPECT_EQ(chunk_byte_runs(Index3{4, 2, 2}, Box3{{0, 1, 0}, {4, 2, 2}}, 1),
            (std::vector<ByteRun>{{4, 4}, {12, 4}}));
  EXPECT_EQ(chunk_byte_runs(Index3{4, 1, 3}, Box3{{0, 0, 0}, {4, 1, 3}}, 1),
            (std::vector<ByteRun>{{0, 12}}));
  EXPECT_TRUE(chunk_byte_runs(chunk, Box3{{2, 2, 2}, {2, 3, 3}}, 1).empty());
  EXPECT_THROW(chunk_byte_runs(chunk, Box3{{0, 0, 0}, {9, 1, 1}}, 1), std::invalid_argument);
  EXPECT_THROW(chunk_byte_runs(chunk, Box3{{-1, 0, 0}, {1, 1, 1}}, 1), std::invalid_argument);
}

// Random parts of random chunks: the runs cover exactly the part's bytes, ascending, apart.
TEST(ChunkRuns, CoverExactlyThePartsBytes) {
  std::mt19937 rng(7);
  auto pick = [&](int64_t lo, int64_t hi) {
    return std::uniform_int_distribution<int64_t>(lo, hi)(rng);
  };
  for (int trial = 0; trial < 2000; ++trial) {
    const Index3 chunk{pick(1, 9), pick(1, 7), pick(1, 5)};
    Box3 part;
    for (int a = 0; a < 3; ++a) {
      part.lo[a] = pick(0, chunk[a] - 1);
      part.hi[a] = pick(part.lo[a] + 1, chunk[a]);
    }
    const uint64_t esize = uint64_t(1) << pick(0, 2);
    const std::vector<ByteRun> runs = chunk_byte_runs(chunk, part, esize);
    std::vector<int> wanted(std::size_t(chunk.product()) * esize, 0), got(wanted.size(), 0);
    for (int64_t z = part.lo.z; z < part.hi.z; ++z)
      for (int64_t y = part.lo.y; y < part.hi.y; ++y)
        for (int64_t x = part.lo.x; x < part.hi.x; ++x)
          for (uint64_t b = 0; b < esize; ++b)
            wanted[((uint64_t(z * chunk.y + y) * uint64_t(chunk.x)) + uint64_t(x)) * esize + b] = 1;
    for (std::size_t i = 0; i < runs.size(); ++i) {
      ASSERT_GT(runs[i].bytes, 0u);
      if (i > 0) {
        // Ascending, and never two runs that touch (they would have been one).
        ASSERT_GT(runs[i].offset, runs[i - 1].offset + runs[i - 1].bytes);
      }
      ASSERT_LE(runs[i].offset + runs[i].bytes, got.size());
      for (uint64_t b = 0; b < runs[i].bytes; ++b) got[runs[i].offset + b] += 1;
    }
    ASSERT_EQ(got, wanted) << "chunk " << chunk.x << "x" << chunk.y << "x" << chunk.z;
  }
}

}  // namespace
}  // namespace svx
