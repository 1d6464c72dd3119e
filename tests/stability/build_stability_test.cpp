// Hard cases of the build (ARCHITECTURE §5): constant and near-constant volumes, one-voxel and
// degenerate volumes, slivers, planes through voxel centres, extreme values through every
// voxel type (u16 0/65535, i16 −32768/32767, f32 NaN/Inf/denormals/extremes), ties everywhere —
// each builds a finite database whose leaves reproduce the input where the method says they
// must, with the same content (content CRC) for any thread count and rank count.

#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <barrier>
#include <cfloat>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <thread>

#include "db/database_reader.h"
#include "db/database_writer.h"
#include "merge/build_driver.h"
#include "merge/database_assembly.h"
#include "merge/octree_builder.h"
#include "partition/octree_layout.h"
#include "pipeline/level_builds.h"
#include "pipeline/loopback_transport.h"
#include "synth/volume_generator.h"

namespace svx {
namespace {

namespace fs = std::filesystem;

fs::path fresh(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("svx-stability-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A raw volume of any voxel type, value f(x, y, z) (cast to T), x fastest.
template <typename T>
std::unique_ptr<VolumeReader> raw_volume(const fs::path& path, Index3 dims, VoxelType type,
                                         const std::function<T(int64_t, int64_t, int64_t)>& f) {
  std::vector<T> data;
  data.reserve(std::size_t(dims.product()));
  for (int64_t z = 0; z < dims.z; ++z)
    for (int64_t y = 0; y < dims.y; ++y)
      for (int64_t x = 0; x < dims.x; ++x) data.push_back(f(x, y, z));
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(data.data()), std::streamsize(data.size() * sizeof(T)));
  VolumeOpenOptions o;
  o.dims = dims;
  o.type = type;
  return open_volume(path.string(), o);
}

BuildConfig config(ValueKind kind, int n = 2, int m = 2, int s = 8) {
  BuildConfig c;
  c.value_kind = kind;
  c.split.block_width = n;
  c.split.overlap = m;
  c.brick_size = s;
  return c;
}

struct Db {
  fs::path path;
  BuildReport report;
};

// Builds on `threads` TBB threads (0: TBB's default), more than this machine has cores if asked:
// a 16-thread arena on two cores still interleaves nested loops the way a 16-core host does.
Db build(const VolumeReader& reader, const BuildConfig& c, const fs::path& out, int threads = 0) {
  std::optional<tbb::global_control> limit;
  std::optional<tbb::task_arena> arena;
  if (threads > 0) {
    limit.emplace(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    arena.emplace(threads);
  }
  Db db{out, {}};
  DatabaseWriter w(out, make_database_header(reader.info(), c), true);
  auto run = [&] { db.report = build_octree(reader, c, w); };
  if (arena)
    arena->execute(run);
  else
    run();
  w.commit();
  return db;
}

uint32_t crc(const fs::path& db) {
  const DatabaseStats s = DatabaseReader(db).scan();
  EXPECT_TRUE(s.problems.empty()) << db;
  return s.content_crc;
}

// The sharp value the leaf level holds at the centre of voxel (x, y, z), and its split voxel.
struct Leaf {
  uint16_t value = 0;
  SplitVoxel voxel;
  bool constant_node = false;
};
Leaf leaf_at(const DatabaseReader& db, int64_t x, int64_t y, int64_t z) {
  const DatabaseHeader& h = db.header();
  const int n = h.block_width, s = h.brick_size;
  const uint32_t d = uint32_t(h.depth_count - 1);
  const int64_t cx = x / n, cy = y / n, cz = z / n;
  const NodeKey key{d, uint32_t(cx / s), uint32_t(cy / s), uint32_t(cz / s)};
  Leaf l;
  const auto brick = db.split_brick(key);
  if (!brick) {
    const auto summary = db.node(key);
    EXPECT_TRUE(summary.has_value());
    l.value = summary ? summary->min_value : 0;
    l.voxel = SplitVoxel::uniform(l.value);
    l.constant_node = true;
    return l;
  }
  l.voxel = brick->voxel(brick->index(int(cx % s), int(cy % s), int(cz % s)));
  const float qx = (float(x % n) + 0.5f) / float(n) - 0.5f,
              qy = (float(y % n) + 0.5f) / float(n) - 0.5f,
              qz = (float(z % n) + 0.5f) / float(n) - 0.5f;
  l.value = l.voxel.sharp_value(qx, qy, qz);
  return l;
}

bool finite_planes(const DatabaseReader& db) {
  bool ok = true;
  db.for_each_node([&](const NodeKey& k, const NodeSummary& s) {
    if (s.is_constant()) return;
    const auto b = db.split_brick(k);
    if (!b) return;
    for (std::size_t i = 0; i < b->count(); ++i) {
      const SplitVoxel v = b->voxel(i);
      if (!v.is_uniform() && !(std::isfinite(v.plane.nx) && std::isfinite(v.plane.ny) &&
                               std::isfinite(v.plane.nz) && std::isfinite(v.plane.d)))
        ok = false;
    }
  });
  return ok;
}

uint64_t split_cells(const BuildReport& r) {
  uint64_t n = 0;
  for (const LevelReport& l : r.levels) n += l.split_cells;
  return n;
}

class StabilityBuild : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fresh(::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(StabilityBuild, ConstantVolumesStoreNoBricks) {
  for (uint16_t v : {uint16_t(0), uint16_t(1), uint16_t(65535)}) {
    const auto r = raw_volume<uint16_t>(dir_ / "c.raw", {40, 33, 19}, VoxelType::kU16,
                                        [&](int64_t, int64_t, int64_t) { return v; });
    for (ValueKind kind : {ValueKind::kLabel, ValueKind::kIntensity}) {
      const Db db = build(*r, config(kind), dir_ / "c.svxdb");
      const DatabaseReader rd(db.path);
      const DatabaseStats st = rd.scan();
      EXPECT_EQ(st.brick_records, 0u) << v;
      EXPECT_EQ(split_cells(db.report), 0u);
      const auto root = rd.node({0, 0, 0, 0});
      ASSERT_TRUE(root.has_value());
      EXPECT_TRUE(root->is_constant());
      EXPECT_EQ(root->min_value, v);
      EXPECT_EQ(leaf_at(rd, 39, 32, 18).value, v);
    }
  }
}

TEST_F(StabilityBuild, NearConstantNoisyIntensityHasNoSplits) {
  // Values 100..108 (range < threshold 10) everywhere: every block is uniform at every level.
  const auto r = raw_volume<uint8_t>(
      dir_ / "n.raw", {48, 48, 48}, VoxelType::kU8,
      [](int64_t x, int64_t y, int64_t z) { return uint8_t(100 + (x * 7 + y * 13 + z * 29) % 9); });
  const Db db = build(*r, config(ValueKind::kIntensity), dir_ / "n.svxdb");
  EXPECT_EQ(split_cells(db.report), 0u);
  const DatabaseReader rd(db.path);
  for (int64_t x : {0, 17, 47}) {
    const uint16_t v = leaf_at(rd, x, x, x).value;
    EXPECT_GE(v, 100);
    EXPECT_LE(v, 108);
  }
}

TEST_F(StabilityBuild, OneVoxelAndLineVolumesBuild) {
  for (Index3 dims :
       {Index3{1, 1, 1}, Index3{1, 1, 37}, Index3{29, 1, 1}, Index3{1, 23, 1}, Index3{2, 1, 65}}) {
    const auto r = raw_volume<uint8_t>(
        dir_ / "l.raw", dims, VoxelType::kU8,
        [](int64_t x, int64_t y, int64_t z) { return uint8_t((x + y + z) % 11 < 5 ? 3 : 9); });
    const Db db = build(*r, config(ValueKind::kLabel), dir_ / "l.svxdb");
    const DatabaseReader rd(db.path);
    EXPECT_TRUE(rd.scan().problems.empty());
    EXPECT_TRUE(finite_planes(rd));
    const uint16_t v = leaf_at(rd, 0, 0, 0).value;
    EXPECT_TRUE(v == 3 || v == 9);
  }
}

TEST_F(StabilityBuild, OneVoxelSliverSurvivesAtTheLeaves) {
  // A one-voxel slab x = 17 of label 1 in 0: every voxel of it is reproduced at the leaves
  // (each 2³ cell holds one sliver column, a linearly separable two-label block).
  const auto r =
      raw_volume<uint8_t>(dir_ / "s.raw", {40, 24, 24}, VoxelType::kU8,
                          [](int64_t x, int64_t, int64_t) { return uint8_t(x == 17 ? 1 : 0); });
  const Db db = build(*r, config(ValueKind::kLabel), dir_ / "s.svxdb");
  const DatabaseReader rd(db.path);
  for (int64_t z = 0; z < 24; ++z)
    for (int64_t y = 0; y < 24; ++y)
      for (int64_t x = 14; x < 21; ++x)
        ASSERT_EQ(leaf_at(rd, x, y, z).value, x == 17 ? 1 : 0) << x << " " << y << " " << z;
}

TEST_F(StabilityBuild, AxisPlanesThroughCellCentresAreExact) {
  // Boundary at x = 17 runs through the middle of leaf cells [16, 18): their planes must be
  // exactly axis-aligned with d = 0 (the codec represents both exactly).
  const auto r =
      raw_volume<uint8_t>(dir_ / "p.raw", {32, 16, 16}, VoxelType::kU8,
                          [](int64_t x, int64_t, int64_t) { return uint8_t(x >= 17 ? 2 : 1); });
  const Db db = build(*r, config(ValueKind::kLabel, 2, 0), dir_ / "p.svxdb");
  const DatabaseReader rd(db.path);
  for (int64_t z = 0; z < 16; z += 3)
    for (int64_t y = 0; y < 16; y += 3) {
      const Leaf l = leaf_at(rd, 16, y, z);
      ASSERT_FALSE(l.voxel.is_uniform());
      EXPECT_EQ(std::abs(l.voxel.plane.nx), 1.0f);
      EXPECT_EQ(l.voxel.plane.ny, 0.0f);
      EXPECT_EQ(l.voxel.plane.nz, 0.0f);
      EXPECT_EQ(l.voxel.plane.d, 0.0f);
      EXPECT_EQ(l.value, 1);
      EXPECT_EQ(leaf_at(rd, 17, y, z).value, 2);
    }
}

TEST_F(StabilityBuild, ExtremeUnsignedSixteenBitValues) {
  const auto r = raw_volume<uint16_t>(
      dir_ / "u.raw", {32, 32, 32}, VoxelType::kU16,
      [](int64_t x, int64_t y, int64_t z) { return uint16_t(2 * x + 3 * y - z > 40 ? 65535 : 0); });
  for (ValueKind kind : {ValueKind::kIntensity, ValueKind::kLabel}) {
    const Db db = build(*r, config(kind), dir_ / "u.svxdb");
    const DatabaseReader rd(db.path);
    EXPECT_EQ(rd.header().value_bits, 16);
    EXPECT_TRUE(finite_planes(rd));
    rd.for_each_node([&](const NodeKey& k, const NodeSummary& s) {
      EXPECT_TRUE(s.min_value == 0 || s.min_value == 65535) << k.depth;
      EXPECT_TRUE(s.max_value == 0 || s.max_value == 65535) << k.depth;
    });
    EXPECT_EQ(leaf_at(rd, 0, 0, 31).value, 0);
    EXPECT_EQ(leaf_at(rd, 31, 31, 0).value, 65535);
  }
}

TEST_F(StabilityBuild, SignedSixteenBitExtremesThroughTheMapping) {
  const auto r = raw_volume<int16_t>(
      dir_ / "i.raw", {24, 24, 24}, VoxelType::kI16,
      [](int64_t x, int64_t, int64_t) { return int16_t(x < 12 ? -32768 : 32767); });
  const Db db = build(*r, config(ValueKind::kIntensity), dir_ / "i.svxdb");
  const DatabaseReader rd(db.path);
  EXPECT_EQ(rd.header().value_offset, -32768.0);
  EXPECT_EQ(rd.header().value_scale, 1.0);
  EXPECT_EQ(leaf_at(rd, 3, 5, 7).value, 0);
  EXPECT_EQ(leaf_at(rd, 20, 5, 7).value, 65535);
  EXPECT_EQ(leaf_at(rd, 11, 0, 0).value, 0);
  EXPECT_EQ(leaf_at(rd, 12, 0, 0).value, 65535);
}

TEST_F(StabilityBuild, FloatNonFiniteAndExtremeInputsAsDocumented) {
  const float nan = std::numeric_limits<float>::quiet_NaN(),
              inf = std::numeric_limits<float>::infinity();
  const float dn = std::numeric_limits<float>::denorm_min();
  // Blocks of 4³ (aligned with the N = 2 cells): NaN, +Inf, −Inf, denormal, FLT_MAX, −FLT_MAX,
  // 0.5, 1.0 by block.
  const float kinds[8] = {nan, inf, -inf, dn, FLT_MAX, -FLT_MAX, 0.5f, 1.0f};
  const auto r = raw_volume<float>(dir_ / "f.raw", {32, 4, 4}, VoxelType::kF32,
                                   [&](int64_t x, int64_t, int64_t) { return kinds[x / 4]; });
  BuildConfig c = config(ValueKind::kIntensity, 2, 0);
  c.f32_range = std::pair{0.0f, 1.0f};
  c.f32_bits = 16;
  const Db db = build(*r, c, dir_ / "f.svxdb");
  const DatabaseReader rd(db.path);
  EXPECT_TRUE(finite_planes(rd));
  const uint16_t want[8] = {0, 65535, 0, 0, 65535, 0, 32768, 65535};
  for (int b = 0; b < 8; ++b)
    for (int64_t x = 4 * b; x < 4 * b + 4; ++x)
      EXPECT_EQ(leaf_at(rd, x, 1, 2).value, want[b]) << "block " << b;
}

TEST_F(StabilityBuild, LabelTiesEverywhereAreFiniteAndThreadIndependent) {
  const auto r = raw_volume<uint8_t>(
      dir_ / "t.raw", {37, 29, 23}, VoxelType::kU8, [](int64_t x, int64_t y, int64_t z) {
        uint32_t h = uint32_t(x * 73856093) ^ uint32_t(y * 19349663) ^ uint32_t(z * 83492791);
        h ^= h >> 13;
        h *= 0x5bd1e995u;
        return uint8_t((h ^ (h >> 15)) % 4);
      });
  const Db one = build(*r, config(ValueKind::kLabel), dir_ / "one.svxdb", 1);
  EXPECT_TRUE(finite_planes(DatabaseReader(one.path)));
  for (int threads : {2, 16}) {
    const Db many = build(*r, config(ValueKind::kLabel), dir_ / "many.svxdb", threads);
    EXPECT_EQ(crc(one.path), crc(many.path)) << threads << " threads";
  }
}

// A tilted two-material volume with noise: splits at every level.
uint8_t tilted(int64_t x, int64_t y, int64_t z) {
  const bool high = 3 * x + 2 * y + 5 * z > 200 || (x - 20) * (x - 20) + (z - 30) * (z - 30) < 120;
  return uint8_t((high ? 170 : 40) + (x * 7 + y * 13 + z * 3) % 17);
}

TEST_F(StabilityBuild, IntensityBuildIsThreadIndependent) {
  const auto r = raw_volume<uint8_t>(dir_ / "v.raw", {96, 96, 96}, VoxelType::kU8, tilted);
  for (TwoMeansSolver solver : {TwoMeansSolver::kLloyd, TwoMeansSolver::kExact}) {
    BuildConfig c = config(ValueKind::kIntensity, 4, 1);
    c.split.solver = solver;
    const Db one = build(*r, c, dir_ / "one.svxdb", 1);
    EXPECT_GT(split_cells(one.report), 0u);
    for (int threads : {2, 16}) {
      const Db many = build(*r, c, dir_ / "many.svxdb", threads);
      EXPECT_EQ(crc(one.path), crc(many.path)) << threads << " threads";
    }
  }
}

// Anisotropic CT-like input at 1 : 1 : 5 (issue 15): gradients, blur, noise and a one-voxel
// feature through the error-fitted construction and the mean inner resampling, against the
// paper's construction: both finite and identical on 1, 2 and 16 threads; the new one splits
// less on noise and keeps the one-voxel feature at the leaves.
TEST_F(StabilityBuild, AnisotropicOneToFiveCtIsThreadIndependent) {
  synth::Scene scene;
  scene.dims = {48, 40, 12};
  scene.spacing = {1.0, 1.0, 5.0};
  scene.kind = ValueKind::kIntensity;
  scene.type = VoxelType::kU16;
  scene.background = 500;
  scene.background_gradient = {3.0, 0.0, 20.0};
  scene.smooth_width = 1.5;
  scene.noise_sigma = 60.0;
  scene.seed = 5;
  scene.shapes.push_back({synth::Sphere{{24.0, 20.0, 30.0}, 17.0}, 16000, {40.0, -10.0, 6.0}});
  scene.shapes.push_back({synth::Slab{synth::normalized({1.0, 0.2, 0.05}), 30.0, 1.0}, 40000, {}});
  scene.shapes.push_back({synth::Sphere{{14.5, 20.5, 27.5}, 0.6}, 65535, {}});
  synth::GenerateOptions go;
  go.sync = false;
  synth::generate_volume(scene, (dir_ / "ct.nhdr").string(), go);
  const auto reader = open_volume((dir_ / "ct.nhdr").string());
  ASSERT_EQ(reader->info().spacing[2], 5.0);
  uint64_t splits[2] = {0, 0};
  for (int old = 0; old < 2; ++old) {
    BuildConfig c = config(ValueKind::kIntensity);
    if (old == 1) {
      c.split.choice = c.split.inner_choice = SplitChoice::kThreshold;
      c.split.inner_resample = InnerResample::kDominant;
    }
    const Db one = build(*reader, c, dir_ / "one.svxdb", 1);
    splits[old] = split_cells(one.report);
    const DatabaseReader db(one.path);
    EXPECT_TRUE(finite_planes(db));
    if (old == 0) {
      // The one-voxel calcification (voxel 14, 20, 5) survives at the leaves, far above its
      // surroundings (the blur spreads it a little: not exactly 65535).
      EXPECT_GT(leaf_at(db, 14, 20, 5).value, 30000);
    }
    for (int threads : {2, 16}) {
      const Db many = build(*reader, c, dir_ / "many.svxdb", threads);
      EXPECT_EQ(crc(one.path), crc(many.path)) << threads << " threads, old " << old;
    }
  }
  EXPECT_GT(splits[0], 0u);
}

// The build driver with `ranks` ranks as threads on the loopback transport, as svx-build's MPI
// ranks run it. Returns the content CRC; `units_built` gets every rank's count.
uint32_t build_ranks(const VolumeReader& reader, const BuildConfig& c, int ranks,
                     const fs::path& dir, uint64_t& units_built) {
  const fs::path out = dir / "ranks.svxdb";
  run_loopback_ranks(ranks, [&](Transport& transport) {
    BuildRun run;
    run.input = "v";
    run.output = out;
    run.overwrite = true;
    run.restart = true;
    // The root assembles into a writer of its own: no metadata, the content of build().
    std::optional<DatabaseWriter> writer;
    if (transport.root()) writer.emplace(out, make_database_header(reader.info(), c), true);
    const BuildReport report = run_build(reader, c, run, transport, writer ? &*writer : nullptr);
    if (transport.root()) {
      writer->commit();
      units_built = 0;
      for (const RankReport& r : report.ranks) units_built += r.units_built;
    }
  });
  return crc(out);
}

TEST_F(StabilityBuild, HardVolumeIsRankIndependent) {
  // Extremes and slivers: 0/255 values, a one-voxel plane at z = 48, a constant region, on 1 and
  // 3 ranks claiming units from the shared queue.
  const auto r = raw_volume<uint8_t>(dir_ / "r.raw", {24, 20, 96}, VoxelType::kU8,
                                     [](int64_t x, int64_t y, int64_t z) {
                                       if (z == 48) return uint8_t(255);
                                       if (x < 6) return uint8_t(0);
                                       return uint8_t(x + 2 * y > 30 ? 255 : 0);
                                     });
  // Inner M = 0 (the default) and 2 (inner nodes read their children's neighbours).
  for (ValueKind kind : {ValueKind::kLabel, ValueKind::kIntensity}) {
    for (int inner : {0, 2}) {
      BuildConfig c = config(kind);
      c.inner_overlap = inner;
      const Db one = build(*r, c, dir_ / "one.svxdb");
      fs::remove_all(dir_ / "three");
      fs::create_directories(dir_ / "three");
      uint64_t built = 0;
      EXPECT_EQ(build_ranks(*r, c, 3, dir_ / "three", built), crc(one.path))
          << value_kind_name(kind) << " inner M " << inner;
      // Every unit of every level was built exactly once, by one of the ranks.
      const BuildPlan plan(make_plan_inputs(r->info(), c, 0));
      uint64_t units = 0;
      for (int d = 0; d <= plan.layout().leaf_depth(); ++d) units += plan.units(d).size();
      EXPECT_EQ(built, units);
    }
  }
}

TEST_F(StabilityBuild, InnerLevelsStayFiniteOnAdversarialLabels) {
  // Slivers in all three directions, a checkerboard corner and three labels meeting along
  // lines: every level is built from dominant values of the one below.
  const auto r = raw_volume<uint8_t>(dir_ / "a.raw", {64, 64, 64}, VoxelType::kU8,
                                     [](int64_t x, int64_t y, int64_t z) {
                                       if (x == 31 || y == 40 || z == 9) return uint8_t(4);
                                       if (x < 8 && y < 8 && z < 8)
                                         return uint8_t((x + y + z) % 2 ? 1 : 2);
                                       return uint8_t(x > y ? (y > z ? 1 : 2) : 3);
                                     });
  for (int inner : {0, 1, 2}) {
    BuildConfig c = config(ValueKind::kLabel, 2, 2, 8);
    c.inner_overlap = inner;
    const Db db = build(*r, c, dir_ / "a.svxdb");
    const DatabaseReader rd(db.path);
    EXPECT_TRUE(finite_planes(rd)) << "inner M " << inner;
    EXPECT_GE(db.report.levels.size(), 3u);
    for (const LevelReport& l : db.report.levels)
      EXPECT_GT(l.split_cells, 0u) << "depth " << l.depth << " inner M " << inner;
    rd.for_each_node([&](const NodeKey&, const NodeSummary& s) { EXPECT_LE(s.max_value, 4); });
  }
}

}  // namespace
}  // namespace svx
