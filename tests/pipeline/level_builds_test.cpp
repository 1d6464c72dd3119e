// The build driver (merge/build_driver.h) in one process: the database content (its content
// CRC, db/database_reader.h) must not depend on how the work is cut up — narrow memory-limited
// tiles or whole rows, one rank or several ranks claiming units (threads on the loopback
// transport here, MPI in svx-build) — and a build interrupted after some units resumes to the
// same content.

#include "pipeline/level_builds.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

#include "db/database_reader.h"
#include "db/database_writer.h"
#include "merge/build_driver.h"
#include "merge/octree_builder.h"
#include "pipeline/loopback_transport.h"
#include "test_volume.h"

namespace svx {
namespace {

namespace fs = std::filesystem;
using svx::testing::fresh_temp_dir;
using svx::testing::write_u8_volume;

// Two materials split by a tilted plane, plus noise on the intensities: plenty of split voxels
// at every depth and across every slab boundary.
uint8_t scene(int64_t x, int64_t y, int64_t z, ValueKind kind) {
  const bool high = 3 * x + 2 * y + 5 * z > 260 || (x - 20) * (x - 20) + (z - 30) * (z - 30) < 150;
  if (kind == ValueKind::kLabel) return high ? uint8_t(1 + (y / 9) % 3) : 0;
  return uint8_t((high ? 170 : 40) + (x * 7 + y * 13 + z * 3) % 17);
}

struct Fixture {
  fs::path dir;
  Index3 dims;
  BuildConfig config;
  std::unique_ptr<VolumeReader> reader;

  // `mi`: the inner levels' overlap (< 0: the leaves' M, which makes the ranks exchange halos).
  Fixture(const std::string& name, Index3 d, ValueKind kind, int n, int m, int mi = -1)
      : dir(fresh_temp_dir(name)), dims(d) {
    write_u8_volume(dir / "v.raw", dims,
                    [&](int64_t x, int64_t y, int64_t z) { return scene(x, y, z, kind); });
    config.value_kind = kind;
    config.split.block_width = n;
    config.split.overlap = m;
    config.inner_overlap = mi < 0 ? m : mi;
    config.brick_size = 8;
    VolumeOpenOptions options;
    options.dims = dims;
    options.type = VoxelType::kU8;
    reader = open_volume((dir / "v.raw").string(), options);
  }
  ~Fixture() { fs::remove_all(dir); }

  DatabaseHeader header() const { return make_database_header(reader->info(), config); }

  uint32_t crc_of(const fs::path& db) const {
    const DatabaseStats stats = DatabaseReader(db).scan();
    EXPECT_TRUE(stats.problems.empty()) << db;
    return stats.content_crc;
  }

  // build_octree: one rank, optional memory limit.
  uint32_t single(const std::string& name, uint64_t memory_limit = 0) const {
    const fs::path out = dir / (name + ".svxdb");
    {
      DatabaseWriter writer(out, header(), true);
      build_octree(*reader, config, writer, {}, {}, memory_limit);
      writer.commit();
    }
    return crc_of(out);
  }
};

// The leaf level's claim order: every unit in exactly one group; pairs are rows y, y + 1 (y
// even) of one layer and tile; the last 2 × ranks units are claimed one by one (the tail's
// grain), and the inner levels one by one throughout.
TEST(LevelBuilds, ClaimGroupsPairRowsAndEndInSingles) {
  const Fixture f("claim_groups", {96, 80, 72}, ValueKind::kLabel, 2, 1);
  const BuildPlan plan(make_plan_inputs(f.reader->info(), f.config, 0));
  const int leaf = plan.layout().leaf_depth();
  const std::vector<WorkUnit> units = plan.units(leaf);
  ASSERT_GT(units.size(), 12u);
  for (int ranks : {1, 2, 3}) {
    const auto groups = claim_groups(plan, leaf, true, units, ranks);
    std::vector<int> seen(units.size(), 0);
    std::size_t pairs = 0;
    for (const auto& g : groups) {
      ASSERT_TRUE(g.size() == 1 || g.size() == 2);
      for (std::size_t i : g) ++seen[i];
      if (g.size() == 2) {
        ++pairs;
        const WorkUnit &a = units[g[0]], &b = units[g[1]];
        EXPECT_EQ(a.y % 2, 0);
        EXPECT_EQ(b.y, a.y + 1);
        EXPECT_EQ(b.z, a.z);
        EXPECT_EQ(b.x_begin, a.x_begin);
      }
    }
    EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int k) { return k == 1; }));
    EXPECT_GT(pairs, 0u);
    const std::size_t tail = 2 * std::size_t(ranks);
    for (std::size_t k = groups.size() - tail; k < groups.size(); ++k)
      EXPECT_EQ(groups[k].size(), 1u) << ranks << " ranks, group " << k;
  }
  for (const auto& g : claim_groups(plan, leaf - 1, false, plan.units(leaf - 1), 2))
    EXPECT_EQ(g.size(), 1u);
}

TEST(LevelBuilds, MemoryLimitedTilesGiveTheSameContent) {
  for (ValueKind kind : {ValueKind::kLabel, ValueKind::kIntensity}) {
    const Fixture f("tiles", {150, 40, 36}, kind, 2, 2);
    const BuildPlan unlimited(make_plan_inputs(f.reader->info(), f.config, 0));
    ASSERT_EQ(unlimited.tile_width(), 10);  // ⌈150 / 16⌉ leaf nodes per row
    // The smallest limits that fit one-node and three-node tiles.
    auto limit_for = [&](int64_t tile) {
      uint64_t need = 0;
      for (int d = 0; d <= unlimited.layout().leaf_depth(); ++d) {
        need = std::max(
            need, unlimited.unit_memory(d, std::min(tile, unlimited.layout().node_counts(d).x)));
      }
      return need;
    };
    ASSERT_EQ(BuildPlan(make_plan_inputs(f.reader->info(), f.config, limit_for(1))).tile_width(),
              1);
    ASSERT_EQ(BuildPlan(make_plan_inputs(f.reader->info(), f.config, limit_for(3))).tile_width(),
              3);
    const uint32_t whole = f.single("whole");
    EXPECT_EQ(f.single("narrow", limit_for(1)), whole) << "one-node tiles";
    EXPECT_EQ(f.single("medium", limit_for(3)), whole)
        << "three-node tiles (the last one of a row shorter)";
    // The digest sees a real change (otherwise equality would prove nothing).
    Fixture g("tiles-other", {150, 40, 36}, kind, 2, 1);
    EXPECT_NE(g.single("m1"), whole);
    Fixture inner("tiles-inner", {150, 40, 36}, kind, 2, 2, 0);
    EXPECT_NE(inner.single("inner0"), whole) << "the inner overlap changes the inner levels";
  }
}

// The build driver with `ranks` ranks as threads on the loopback transport (svx-build runs the
// same driver over MPI). `stop_after` > 0: every rank stops (as if killed) after committing that
// many units, and the build is then resumed from the work directory.
uint32_t multi_rank(const Fixture& f, int ranks, const std::string& name, uint64_t stop_after = 0) {
  struct Stop {};
  const fs::path out = f.dir / (name + ".svxdb");
  auto run_ranks = [&](uint64_t limit) {
    std::size_t found = 0;
    run_loopback_ranks(ranks, [&](Transport& transport) {
      BuildRun run;
      run.input = "v.raw";
      run.output = out;
      run.overwrite = true;
      uint64_t built = 0;
      run.after_unit = [&](const WorkUnit&, bool skipped) {
        if (!skipped && limit && ++built == limit) throw Stop{};
      };
      // The root assembles into a writer of its own (no metadata: the content of single()).
      std::optional<DatabaseWriter> writer;
      if (transport.root()) writer.emplace(out, f.header(), true);
      const BuildReport report =
          run_build(*f.reader, f.config, run, transport, writer ? &*writer : nullptr);
      if (transport.root()) {
        writer->commit();
        found = report.resumed_units_found;
        EXPECT_EQ(report.ranks.size(), std::size_t(ranks));
      }
    });
    return found;
  };
  if (stop_after) {
    EXPECT_THROW(run_ranks(stop_after), Stop);
    EXPECT_GE(run_ranks(0), stop_after) << "the resumed build found the committed units";
  } else {
    EXPECT_EQ(run_ranks(0), 0u);
  }
  EXPECT_FALSE(fs::exists(out.string() + ".work"))
      << "the work directory is removed after the commit";
  return f.crc_of(out);
}

TEST(LevelBuilds, SeveralRanksGiveTheSameContentAsOneRank) {
  // Ranks claim units of each level from the shared queue in whatever order their threads run;
  // inner overlaps reach into units other ranks built.
  struct Case {
    ValueKind kind;
    int n, m, mi;  // mi: inner levels' M (> 0: inner nodes read their children's neighbours)
  };
  for (const Case c : {Case{ValueKind::kLabel, 2, 2, 2}, Case{ValueKind::kLabel, 2, 1, 1},
                       Case{ValueKind::kLabel, 2, 2, 0}, Case{ValueKind::kIntensity, 2, 2, 2},
                       Case{ValueKind::kIntensity, 2, 0, 1}, Case{ValueKind::kIntensity, 4, 2, 2},
                       Case{ValueKind::kLabel, 4, 1, 1}}) {
    SCOPED_TRACE(std::string(value_kind_name(c.kind)) + " N=" + std::to_string(c.n) +
                 " M=" + std::to_string(c.m) + " inner M=" + std::to_string(c.mi));
    const Fixture f("ranks", {40, 36, 96}, c.kind, c.n, c.m, c.mi);
    const uint32_t one = f.single("one");
    EXPECT_EQ(multi_rank(f, 2, "two"), one);
    EXPECT_EQ(multi_rank(f, 3, "three"), one);
    EXPECT_EQ(multi_rank(f, 5, "five"), one);
  }
}

TEST(LevelBuilds, ResumingAfterAnInterruptedLeafPhaseGivesTheSameContent) {
  const Fixture f("resume", {40, 36, 96}, ValueKind::kLabel, 2, 2);
  const uint32_t one = f.single("one");
  // Ranks stop after 2 of their units (the others are released from the next barrier), then the
  // whole build runs again and skips what was committed.
  EXPECT_EQ(multi_rank(f, 2, "two", 2), one);
}

// One build of `f` into `out` by `ranks` ranks as threads on the loopback transport, each rank's
// BuildRun::after_unit made by `after_unit_of(rank)`; the root assembles into a writer of its own.
void build_on_loopback(const Fixture& f, int ranks, const fs::path& out,
                       const std::function<UnitCallback(int rank)>& after_unit_of) {
  run_loopback_ranks(ranks, [&](Transport& transport) {
    BuildRun run;
    run.input = "v.raw";
    run.output = out;
    run.overwrite = true;
    run.after_unit = after_unit_of(transport.rank());
    std::optional<DatabaseWriter> writer;
    if (transport.root()) writer.emplace(out, f.header(), true);
    run_build(*f.reader, f.config, run, transport, writer ? &*writer : nullptr);
    if (writer) writer->commit();
  });
}

// No barrier between levels: a rank out of leaf units builds inner units while another rank is
// still busy with its last leaf unit, and the content is that of one rank.
TEST(LevelBuilds, ARankOutOfUnitsGoesOnToTheLevelAboveWhileAnotherFinishes) {
  const Fixture f("overlap", {40, 36, 96}, ValueKind::kLabel, 2, 2);
  const uint32_t one = f.single("one");
  const fs::path out = f.dir / "two.svxdb";
  using Clock = std::chrono::steady_clock;
  std::mutex m;
  std::optional<Clock::time_point> first_inner_on_0, last_leaf_done_on_1;
  int leaf_depth = -1;  // the deepest unit seen: every rank's first unit is a leaf unit
  build_on_loopback(f, 2, out, [&](int rank) -> UnitCallback {
    return [&, rank](const WorkUnit& unit, bool) {
      int leaf_now;
      {
        std::lock_guard lock(m);
        leaf_now = leaf_depth = std::max(leaf_depth, unit.depth);
      }
      if (rank == 1 && unit.depth == leaf_now) {
        // A slow rank: long after each of its leaf units is committed — long also against a
        // unit's build under the sanitizers on a loaded machine (150 ms once failed there: rank
        // 0's leaves took long enough that every inner unit it claimed waited for rank 1's last).
        std::this_thread::sleep_for(std::chrono::milliseconds(500));
        std::lock_guard lock(m);
        last_leaf_done_on_1 = Clock::now();
      } else if (rank == 0 && unit.depth < leaf_now) {
        std::lock_guard lock(m);
        if (!first_inner_on_0) first_inner_on_0 = Clock::now();
      }
    };
  });
  ASSERT_TRUE(last_leaf_done_on_1.has_value()) << "rank 1 built no leaf unit";
  ASSERT_TRUE(first_inner_on_0.has_value()) << "rank 0 built no inner unit";
  EXPECT_LT(*first_inner_on_0, *last_leaf_done_on_1)
      << "rank 0 waited for rank 1's last leaf unit before building the level above";
  EXPECT_EQ(f.crc_of(out), one);
}

// A reader whose first read takes `delay` longer: the rank holding it is slow to commit its
// first unit (BuildRun::after_unit runs only once a unit is committed).
class SlowFirstRead final : public VolumeReader {
 public:
  SlowFirstRead(const VolumeReader& inner, std::chrono::milliseconds delay)
      : inner_(inner), delay_(delay) {
    info_ = inner.info();
  }
  void read_box(const Box3& box, std::span<std::byte> dst) const override {
    if (!slept_.exchange(true)) std::this_thread::sleep_for(delay_);
    inner_.read_box(box, dst);
  }

 private:
  const VolumeReader& inner_;
  std::chrono::milliseconds delay_;
  mutable std::atomic<bool> slept_{false};
};

// A rank waiting for another rank's unit reads that rank's segment when told of its commit
// (Transport::announce_commit), not the whole work directory every few milliseconds. Rank 1's
// first leaf unit takes 0.7 s; rank 0 builds everything else meanwhile, and the inner units above
// that leaf wait for it. The whole directory is read only after a second without a notice,
// so at most once per second waited (polling read it hundreds of times).
TEST(LevelBuilds, AWaitingRankReadsTheSegmentsItIsToldOf) {
  const Fixture f("notices", {40, 36, 96}, ValueKind::kLabel, 2, 2);
  const uint32_t one = f.single("one");
  const fs::path out = f.dir / "two.svxdb";
  const SlowFirstRead slow(*f.reader, std::chrono::milliseconds(700));
  BuildReport root_report;
  run_loopback_ranks(2, [&](Transport& transport) {
    BuildRun run;
    run.input = "v.raw";
    run.output = out;
    run.overwrite = true;
    std::optional<DatabaseWriter> writer;
    if (transport.root()) writer.emplace(out, f.header(), true);
    const VolumeReader& reader =
        transport.rank() == 1 ? static_cast<const VolumeReader&>(slow) : *f.reader;
    BuildReport r = run_build(reader, f.config, run, transport, writer ? &*writer : nullptr);
    if (writer) {
      writer->commit();
      root_report = std::move(r);
    }
  });
  ASSERT_EQ(root_report.ranks.size(), 2u);
  const RankReport& waiter = root_report.ranks[0];
  ASSERT_GT(waiter.wait_seconds, 0.1) << "rank 0 never waited for rank 1: the test proves nothing";
  EXPECT_GE(waiter.segment_refreshes, 1u);
  EXPECT_LE(double(waiter.directory_refreshes), waiter.wait_seconds + 1.0)
      << "rank 0 waited " << waiter.wait_seconds << " s";
  EXPECT_EQ(f.crc_of(out), one);
}

// A rank that fails leaves a claimed unit unbuilt (the second of its pair of rows); the rank
// waiting for it in the level above is released (the build fails with the first rank's error,
// no hang), and the next run resumes to the same content.
TEST(LevelBuilds, ARankWaitingForAFailedRanksUnitIsReleased) {
  const Fixture f("failed", {40, 36, 96}, ValueKind::kLabel, 2, 2);
  const uint32_t one = f.single("one");
  const fs::path out = f.dir / "two.svxdb";
  auto build = [&](bool fail) {
    build_on_loopback(f, 2, out, [&](int rank) -> UnitCallback {
      auto units = std::make_shared<std::atomic<int>>(0);
      return [fail, rank, units](const WorkUnit&, bool) {
        if (fail && rank == 1 && ++*units == 1) {
          std::this_thread::sleep_for(std::chrono::milliseconds(100));  // rank 0 runs ahead
          throw std::runtime_error("rank 1 broke down");
        }
      };
    });
  };
  try {
    build(true);
    ADD_FAILURE() << "the build went through without rank 1";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "rank 1 broke down");
  }
  EXPECT_FALSE(fs::exists(out)) << "a failed build leaves no database";
  build(false);
  EXPECT_EQ(f.crc_of(out), one);
}

}  // namespace
}  // namespace svx
