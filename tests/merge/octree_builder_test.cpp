// The single-process build end to end: raw volume → database → read back. Checks the level
// structure, that split voxels reproduce the volume at leaves and inner levels, constant-node
// elision, determinism across thread counts, and that a failed build or assembly leaves no
// database.

#include "merge/octree_builder.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "../pipeline/test_volume.h"
#include "core/durable_file.h"
#include "core/error.h"
#include "db/database_reader.h"
#include "db/database_writer.h"
#include "merge/database_assembly.h"
#include "merge/database_metadata.h"
#include "pipeline/build_setup.h"

namespace svx {
namespace {

using svx::testing::fresh_temp_dir;
using svx::testing::write_u8_volume;

struct Built {
  std::filesystem::path path;
  BuildReport report;
};

Built build(const std::filesystem::path& volume, Index3 dims, const BuildConfig& config,
            const std::filesystem::path& out, int threads = 2) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
  VolumeOpenOptions options;
  options.dims = dims;
  options.type = VoxelType::kU8;
  const auto reader = open_volume(volume.string(), options);
  DatabaseWriter writer(out, make_database_header(reader->info(), config), true);
  BuildReport report = build_octree(*reader, config, writer);
  writer.put_metadata(make_database_metadata(config, report, volume.string()));
  writer.commit();
  return {out, report};
}

// The sharp value at the centre of source voxel (x, y, z), reconstructed from depth `depth`.
uint16_t sample_database(const DatabaseReader& db, int depth, int64_t x, int64_t y, int64_t z) {
  const DatabaseHeader& h = db.header();
  const int64_t cell = int64_t(h.block_width) << (h.depth_count - 1 - depth);
  const int64_t s = h.brick_size;
  const int64_t cx = x / cell, cy = y / cell, cz = z / cell;
  const NodeKey key{uint32_t(depth), uint32_t(cx / s), uint32_t(cy / s), uint32_t(cz / s)};
  const auto summary = db.node(key);
  if (!summary) throw std::runtime_error("missing node " + to_string(key));
  if (summary->is_constant()) return summary->min_value;
  const auto brick = db.split_brick(key);
  if (!brick) throw std::runtime_error("missing brick " + to_string(key));
  const SplitVoxel v = brick->voxel(brick->index(int(cx % s), int(cy % s), int(cz % s)));
  auto local = [&](int64_t p, int64_t c) {
    return float((double(p) + 0.5) / double(cell) - double(c) - 0.5);
  };
  return v.sharp_value(local(x, cx), local(y, cy), local(z, cz));
}

BuildConfig label_config(int n, int m, int s) {
  BuildConfig c;
  c.value_kind = ValueKind::kLabel;
  c.split.block_width = n;
  c.split.overlap = m;
  c.brick_size = s;
  return c;
}

TEST(OctreeBuilder, LevelsNodesAndConstantElision) {
  const auto dir = fresh_temp_dir("levels");
  const Index3 dims{70, 40, 33};  // not multiples of a brick
  // Label 1 only in the lower-x part: the high-x leaves are constant 0.
  write_u8_volume(dir / "v.raw", dims, [](int64_t x, int64_t y, int64_t z) {
    return uint8_t(x < 20 && (y + z) % 7 < 4 ? 1 : 0);
  });
  const Built b = build(dir / "v.raw", dims, label_config(2, 1, 8), dir / "v.svxdb");
  const DatabaseReader db(b.path);
  const DatabaseHeader& h = db.header();
  EXPECT_EQ(h.depth_count, 4);  // 16 · 2³ = 128 ≥ 70
  EXPECT_EQ(h.dims, dims);
  EXPECT_EQ(h.value_kind, ValueKind::kLabel);
  const DatabaseStats stats = db.scan();
  EXPECT_TRUE(stats.problems.empty());
  ASSERT_EQ(stats.nodes_per_depth.size(), 4u);
  EXPECT_EQ(stats.nodes_per_depth[3], 5u * 3 * 3);
  EXPECT_EQ(stats.nodes_per_depth[0], 1u);
  EXPECT_LT(stats.bricks_per_depth[3], stats.nodes_per_depth[3]) << "constant leaves are elided";
  const auto far = db.node({3, 4, 0, 0});
  ASSERT_TRUE(far.has_value());
  EXPECT_TRUE(far->is_constant());
  EXPECT_EQ(far->min_value, 0);
  EXPECT_FALSE(db.split_brick({3, 4, 0, 0}).has_value());
  const nlohmann::json meta = db.metadata();
  EXPECT_EQ(meta["build"]["block_width"], 2);
  EXPECT_EQ(meta["histogram"]["counts"][1].get<uint64_t>() +
                meta["histogram"]["counts"][0].get<uint64_t>(),
            uint64_t(dims.product()));
}

TEST(OctreeBuilder, LeavesReproduceAHalfSpaceAwayFromTheBoundary) {
  const auto dir = fresh_temp_dir("halfspace");
  const Index3 dims{48, 48, 48};
  const double nx = 0.6, ny = 0.48, nz = 0.64, offset = 36.0;  // unit normal
  auto inside = [&](double x, double y, double z) { return nx * x + ny * y + nz * z > offset; };
  write_u8_volume(dir / "v.raw", dims, [&](int64_t x, int64_t y, int64_t z) {
    return uint8_t(inside(double(x) + 0.5, double(y) + 0.5, double(z) + 0.5) ? 5 : 2);
  });
  for (int n : {2, 4}) {
    const Built b = build(dir / "v.raw", dims, label_config(n, 2, 8), dir / "v.svxdb");
    const DatabaseReader db(b.path);
    const int leaf = db.header().depth_count - 1;
    int wrong = 0, checked = 0;
    for (int64_t z = 0; z < dims.z; ++z)
      for (int64_t y = 0; y < dims.y; ++y)
        for (int64_t x = 0; x < dims.x; ++x) {
          const double d =
              nx * (double(x) + 0.5) + ny * (double(y) + 0.5) + nz * (double(z) + 0.5) - offset;
          if (std::fabs(d) < 1.0) continue;
          ++checked;
          wrong += sample_database(db, leaf, x, y, z) != (d > 0 ? 5 : 2);
        }
    EXPECT_GT(checked, 90000);
    EXPECT_EQ(wrong, 0) << "N=" << n;
  }
}

TEST(OctreeBuilder, InnerLevelsKeepASphereSilhouette) {
  const auto dir = fresh_temp_dir("sphere");
  const Index3 dims{64, 64, 64};
  const double c = 32.0, r = 20.0;
  write_u8_volume(dir / "v.raw", dims, [&](int64_t x, int64_t y, int64_t z) {
    const double dx = double(x) + 0.5 - c, dy = double(y) + 0.5 - c, dz = double(z) + 0.5 - c;
    return uint8_t(dx * dx + dy * dy + dz * dz < r * r ? 7 : 0);
  });
  const Built b = build(dir / "v.raw", dims, label_config(2, 2, 4), dir / "v.svxdb");
  const DatabaseReader db(b.path);
  ASSERT_EQ(db.header().depth_count, 4);
  // At every depth whose cells are at most half the radius (a plane cannot follow a sphere
  // across a cell as wide as the sphere: depth 0 here has 16-voxel cells for r = 20), voxels
  // farther than one cell width from the sphere are classified right.
  for (int depth = 1; depth < 4; ++depth) {
    const double cell = double(2 << (3 - depth));
    int wrong = 0, checked = 0;
    for (int64_t z = 0; z < dims.z; z += 3)
      for (int64_t y = 0; y < dims.y; y += 3)
        for (int64_t x = 0; x < dims.x; x += 3) {
          const double dx = double(x) + 0.5 - c, dy = double(y) + 0.5 - c, dz = double(z) + 0.5 - c;
          const double d = std::sqrt(dx * dx + dy * dy + dz * dz) - r;
          if (std::fabs(d) < cell) continue;
          ++checked;
          wrong += sample_database(db, depth, x, y, z) != (d < 0 ? 7 : 0);
        }
    EXPECT_GT(checked, 1000) << depth;
    EXPECT_EQ(wrong, 0) << "depth " << depth;
  }
}

// Two materials with a little texture each, in oblique layers: an intensity volume that splits.
void write_layered_volume(const std::filesystem::path& path, Index3 dims) {
  write_u8_volume(path, dims, [](int64_t x, int64_t y, int64_t z) {
    return uint8_t((x * 7 + y * 3 + z * 5) % 200 < 100 ? 40 + (x + y) % 9 : 180 + z % 11);
  });
}

BuildConfig intensity_config() {
  BuildConfig c;
  c.value_kind = ValueKind::kIntensity;
  c.brick_size = 8;
  return c;
}

TEST(OctreeBuilder, IdenticalDatabasesForAnyThreadCount) {
  const auto dir = fresh_temp_dir("threads");
  const Index3 dims{50, 37, 41};
  write_layered_volume(dir / "v.raw", dims);
  const BuildConfig c = intensity_config();
  build(dir / "v.raw", dims, c, dir / "one.svxdb", 1);
  build(dir / "v.raw", dims, c, dir / "two.svxdb", 2);
  const DatabaseReader a(dir / "one.svxdb"), b(dir / "two.svxdb");
  EXPECT_EQ(a.header(), b.header());
  int compared = 0;
  a.for_each_node([&](const NodeKey& key, const NodeSummary& s) {
    EXPECT_EQ(b.node(key), std::optional(s)) << to_string(key);
    EXPECT_EQ(a.split_brick(key), b.split_brick(key)) << to_string(key);
    ++compared;
  });
  EXPECT_EQ(compared, 4 * 3 * 3 + 2 * 2 * 2 + 1);
  EXPECT_EQ(a.metadata(), b.metadata());
}

TEST(OctreeBuilder, FailedBuildLeavesNoDatabase) {
  const auto dir = fresh_temp_dir("failed");
  const Index3 dims{16, 16, 16};
  write_u8_volume(dir / "v.raw", dims, [](int64_t, int64_t, int64_t) { return uint8_t(1); });
  std::filesystem::resize_file(dir / "v.raw", 16 * 16 * 10);  // truncated
  VolumeOpenOptions options;
  options.dims = dims;
  options.type = VoxelType::kU8;
  EXPECT_THROW(open_volume((dir / "v.raw").string(), options), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir / "v.svxdb"));
}

// A unit damaged after the build checked its checkpoints (between the levels and the assembly)
// fails the assembly, whose units are read back on several threads, with the error of the
// thread that read it — the segment, the byte and the unit named — and leaves no database.
TEST(OctreeBuilder, AUnitDamagedBeforeTheAssemblyFailsItNamingTheSegment) {
  const auto dir = fresh_temp_dir("damaged-assembly");
  const Index3 dims{64, 48, 40};
  write_layered_volume(dir / "v.raw", dims);
  const BuildConfig c = intensity_config();
  VolumeOpenOptions options;
  options.dims = dims;
  options.type = VoxelType::kU8;
  const auto reader = open_volume((dir / "v.raw").string(), options);
  const DatabaseHeader header = make_database_header(reader->info(), c);
  {
    DatabaseWriter first(dir / "first.svxdb", header, true);
    build_octree(*reader, c, first, {}, dir / "work");  // kept: a work root was given
  }
  const BuildPlan plan(make_plan_inputs(reader->info(), c, 0));
  WorkDirectory work(dir / "work");
  // Resumed as a build would: every unit intact. Then one is damaged on disk.
  ASSERT_GT(work.prepare(build_fingerprint(reader->info().path, reader->info(), c, plan), false),
            4u);
  const WorkInspection found = work.inspect();
  ASSERT_GT(found.units.size(), 4u);
  const WorkInspection::Unit& victim = found.units[found.units.size() / 2];
  const auto segment = dir / "work" / "segments" / found.segments[victim.segment].file;
  std::vector<uint8_t> bytes = read_whole_file(segment);
  bytes[std::size_t(victim.offset + 56 + victim.length / 2)] ^= 0x40;
  write_file_atomically(segment, bytes);

  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const BuildContext context{
      plan, c, header,
      ValueMapping::for_kind(VoxelType::kU8, c.value_kind, c.f32_range, c.f32_bits)};
  std::string message;
  {
    DatabaseWriter out(dir / "out.svxdb", header, true);
    try {
      assemble_database(context, work, out);
    } catch (const FormatError& e) {
      message = e.what();
    }
  }  // not committed: the partial file goes
  EXPECT_NE(message.find(segment.filename().string()), std::string::npos) << message;
  EXPECT_NE(message.find("checksum"), std::string::npos) << message;
  EXPECT_NE(message.find(to_string(victim.unit)), std::string::npos) << message;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.svxdb"));
  EXPECT_FALSE(std::filesystem::exists(dir / "out.svxdb.partial"));
}

}  // namespace
}  // namespace svx
