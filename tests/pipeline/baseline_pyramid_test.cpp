// The nearest and linear baseline pyramids (ARCHITECTURE §2) against a brute-force pyramid computed
// here, independently of pipeline/grid_reduce.h: every cell inside the volume of every depth,
// on a small odd-sized volume whose edges leave parents with 1, 2 or 4 children.
//
//   nearest, labels:      the mode of the children, ties to the smaller label;
//   nearest, intensities: the lower median (the ⌈count/2⌉-th smallest);
//   linear:               the average, rounded half up.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "db/database_reader.h"
#include "db/database_writer.h"
#include "merge/octree_builder.h"
#include "test_volume.h"

namespace svx {
namespace {

namespace fs = std::filesystem;
using svx::testing::fresh_temp_dir;
using svx::testing::write_u8_volume;

const Index3 kDims{37, 29, 23};

// A reproducible pseudo-random value per voxel.
uint32_t hash(int64_t x, int64_t y, int64_t z) {
  uint32_t h = uint32_t(x * 73856093) ^ uint32_t(y * 19349663) ^ uint32_t(z * 83492791);
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  return h ^ (h >> 15);
}

// Labels 0..3 (ties are everywhere) with a constant slab x < 16, so some nodes are elided.
uint8_t label_at(int64_t x, int64_t y, int64_t z) {
  return x < 16 ? 2 : uint8_t(hash(x, y, z) % 4);
}
uint8_t intensity_at(int64_t x, int64_t y, int64_t z) {
  return x < 16 ? 90 : uint8_t(hash(x, y, z) % 256);
}

struct Level {
  Index3 n;
  std::vector<uint16_t> v;
  uint16_t& at(int64_t x, int64_t y, int64_t z) { return v[std::size_t(x + n.x * (y + n.y * z))]; }
};

uint16_t reference_reduce(std::vector<uint16_t> c, Reconstruction rule, ValueKind kind) {
  if (rule == Reconstruction::kLinear) {
    double sum = 0;
    for (uint16_t v : c) sum += v;
    return uint16_t(std::floor(sum / double(c.size()) + 0.5));
  }
  std::sort(c.begin(), c.end());
  if (kind == ValueKind::kIntensity) return c[(c.size() - 1) / 2];
  std::map<uint16_t, int> count;
  for (uint16_t v : c) ++count[v];
  uint16_t best = 0;
  int best_count = 0;
  for (const auto& [value, n] : count) {  // ascending: a later label needs strictly more
    if (n > best_count) best = value, best_count = n;
  }
  return best;
}

// Level 0 = the voxels; level i + 1 halves each axis (rounding up), each parent from the
// children that exist.
std::vector<Level> reference_pyramid(const std::function<uint8_t(int64_t, int64_t, int64_t)>& f,
                                     int depth_count, Reconstruction rule, ValueKind kind) {
  std::vector<Level> levels(1);
  levels[0].n = kDims;
  levels[0].v.resize(std::size_t(kDims.product()));
  for (int64_t z = 0; z < kDims.z; ++z)
    for (int64_t y = 0; y < kDims.y; ++y)
      for (int64_t x = 0; x < kDims.x; ++x) levels[0].at(x, y, z) = f(x, y, z);
  for (int i = 1; i < depth_count; ++i) {
    Level& child = levels.back();
    Level parent;
    parent.n = ceil_div(child.n, int64_t(2));
    parent.v.resize(std::size_t(parent.n.product()));
    for (int64_t z = 0; z < parent.n.z; ++z)
      for (int64_t y = 0; y < parent.n.y; ++y)
        for (int64_t x = 0; x < parent.n.x; ++x) {
          std::vector<uint16_t> c;
          for (int64_t dz = 0; dz < 2; ++dz)
            for (int64_t dy = 0; dy < 2; ++dy)
              for (int64_t dx = 0; dx < 2; ++dx) {
                const int64_t cx = 2 * x + dx, cy = 2 * y + dy, cz = 2 * z + dz;
                if (cx < child.n.x && cy < child.n.y && cz < child.n.z)
                  c.push_back(child.at(cx, cy, cz));
              }
          parent.at(x, y, z) = reference_reduce(c, rule, kind);
        }
    levels.push_back(std::move(parent));
  }
  std::reverse(levels.begin(), levels.end());  // index = depth
  return levels;
}

void check_baseline(Reconstruction rule, ValueKind kind) {
  const fs::path dir = fresh_temp_dir("baseline");
  const auto f = kind == ValueKind::kLabel ? label_at : intensity_at;
  write_u8_volume(dir / "v.raw", kDims, f);
  BuildConfig config;
  config.value_kind = kind;
  config.reconstruction = rule;
  config.brick_size = 4;  // grid bricks of S·N = 8 cells: 4 depths for 37 voxels
  VolumeOpenOptions options;
  options.dims = kDims;
  options.type = VoxelType::kU8;
  const auto reader = open_volume((dir / "v.raw").string(), options);
  {
    DatabaseWriter writer(dir / "v.svxdb", make_database_header(reader->info(), config), true);
    build_octree(*reader, config, writer);
    writer.commit();
  }
  const DatabaseReader db(dir / "v.svxdb");
  const DatabaseHeader& h = db.header();
  ASSERT_EQ(h.reconstruction, rule);
  ASSERT_EQ(h.depth_count, 4);
  const int g = 8;
  const std::vector<Level> expected = reference_pyramid(f, h.depth_count, rule, kind);
  int constant_nodes = 0, wrong = 0;
  for (int d = 0; d < h.depth_count; ++d) {
    const Level& level = expected[std::size_t(d)];
    std::map<NodeKey, std::optional<GridBrick>> bricks;
    std::map<NodeKey, NodeSummary> summaries;
    for (int64_t z = 0; z < level.n.z; ++z)
      for (int64_t y = 0; y < level.n.y; ++y)
        for (int64_t x = 0; x < level.n.x; ++x) {
          const NodeKey key{uint32_t(d), uint32_t(x / g), uint32_t(y / g), uint32_t(z / g)};
          if (!summaries.count(key)) {
            const auto s = db.node(key);
            ASSERT_TRUE(s.has_value()) << to_string(key);
            summaries[key] = *s;
            bricks[key] = db.grid_brick(key);
            ASSERT_EQ(s->is_constant(), !bricks[key].has_value()) << to_string(key);
            constant_nodes += s->is_constant();
          }
          const auto& brick = bricks[key];
          const uint16_t got =
              brick ? brick->values()[brick->index(int(x % g), int(y % g), int(z % g))]
                    : summaries[key].min_value;
          const uint16_t want = const_cast<Level&>(level).at(x, y, z);
          if (got != want && ++wrong <= 10) {
            ADD_FAILURE() << "depth " << d << " cell " << x << "," << y << "," << z << ": " << got
                          << ", expected " << want;
          }
        }
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(constant_nodes, 0) << "the constant slab should elide some leaf bricks";
  fs::remove_all(dir);
}

TEST(BaselinePyramid, NearestLabelsAreTheModeWithTiesToTheSmallerLabel) {
  check_baseline(Reconstruction::kNearest, ValueKind::kLabel);
}
TEST(BaselinePyramid, NearestIntensitiesAreTheLowerMedian) {
  check_baseline(Reconstruction::kNearest, ValueKind::kIntensity);
}
TEST(BaselinePyramid, LinearIsTheAverageRoundedHalfUp) {
  check_baseline(Reconstruction::kLinear, ValueKind::kIntensity);
}

}  // namespace
}  // namespace svx
