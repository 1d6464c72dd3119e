// The build phases of pipeline/level_builds.h in one process: the database content (its content
// CRC, io/database_reader.h) must not depend on how the work is cut up — narrow memory-limited
// tiles or whole rows, one rank or several ranks exchanging halos (threads here, MPI in
// svx-build) — and a rank phase interrupted after some units resumes to the same content.

#include "pipeline/level_builds.h"

#include <gtest/gtest.h>

#include <condition_variable>
#include <map>
#include <mutex>
#include <thread>

#include "io/database_reader.h"
#include "io/database_writer.h"
#include "merge/merge_levels.h"
#include "merge/octree_builder.h"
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
    write_u8_volume(dir / "v.raw", dims, [&](int64_t x, int64_t y, int64_t z) { return scene(x, y, z, kind); });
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

TEST(LevelBuilds, MemoryLimitedTilesGiveTheSameContent) {
  for (ValueKind kind : {ValueKind::kLabel, ValueKind::kIntensity}) {
    const Fixture f("tiles", {150, 40, 36}, kind, 2, 2);
    const BuildPlan unlimited(make_plan_inputs(f.reader->info(), f.config, 1, 0));
    ASSERT_EQ(unlimited.tile_width(), 10);  // ⌈150 / 16⌉ leaf nodes per row
    // The smallest limits that fit one-node and three-node tiles.
    auto limit_for = [&](int64_t tile) {
      uint64_t need = 0;
      for (int d = 0; d <= unlimited.layout().leaf_depth(); ++d) {
        need = std::max(need, unlimited.unit_memory(d, std::min(tile, unlimited.layout().node_counts(d).x)));
      }
      return need;
    };
    ASSERT_EQ(BuildPlan(make_plan_inputs(f.reader->info(), f.config, 1, limit_for(1))).tile_width(), 1);
    ASSERT_EQ(BuildPlan(make_plan_inputs(f.reader->info(), f.config, 1, limit_for(3))).tile_width(), 3);
    const uint32_t whole = f.single("whole");
    EXPECT_EQ(f.single("narrow", limit_for(1)), whole) << "one-node tiles";
    EXPECT_EQ(f.single("medium", limit_for(3)), whole) << "three-node tiles (the last one of a row shorter)";
    // The digest sees a real change (otherwise equality would prove nothing).
    Fixture g("tiles-other", {150, 40, 36}, kind, 2, 1);
    EXPECT_NE(g.single("m1"), whole);
    Fixture inner("tiles-inner", {150, 40, 36}, kind, 2, 2, 0);
    EXPECT_NE(inner.single("inner0"), whole) << "the inner overlap changes the inner levels";
  }
}

// Halo transport between ranks that are threads of this process: each round, every rank posts
// what it sends and waits for its neighbours' posts of the same round.
class LoopbackHub {
 public:
  class Endpoint final : public HaloExchange {
   public:
    Endpoint(LoopbackHub& hub, int rank) : hub_(hub), rank_(rank) {}
    std::pair<std::vector<uint8_t>, std::vector<uint8_t>> exchange(const std::vector<uint8_t>& to_below,
                                                                   const std::vector<uint8_t>& to_above,
                                                                   bool has_below, bool has_above) override {
      std::unique_lock lock(hub_.mutex_);
      hub_.posts_[{rank_, round_}] = {to_below, to_above};
      hub_.changed_.notify_all();
      hub_.changed_.wait(lock, [&] {
        return (!has_below || hub_.posts_.count({rank_ - 1, round_})) &&
               (!has_above || hub_.posts_.count({rank_ + 1, round_}));
      });
      std::pair<std::vector<uint8_t>, std::vector<uint8_t>> got;
      if (has_below) got.first = hub_.posts_[{rank_ - 1, round_}].second;   // what it sent up
      if (has_above) got.second = hub_.posts_[{rank_ + 1, round_}].first;   // what it sent down
      ++round_;
      return got;
    }

   private:
    LoopbackHub& hub_;
    int rank_;
    int round_ = 0;
  };

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::map<std::pair<int, int>, std::pair<std::vector<uint8_t>, std::vector<uint8_t>>> posts_;
};

// svx-build's phases with `ranks` ranks as threads, into `out`. A rank that throws is reported.
// `stop_after` > 0: every rank stops (as if killed) after committing that many units, and the
// build is then resumed from the work directory.
uint32_t multi_rank(const Fixture& f, int ranks, const std::string& name, uint64_t stop_after = 0) {
  const BuildPlan plan(make_plan_inputs(f.reader->info(), f.config, ranks, 0));
  const DatabaseHeader header = f.header();
  const BuildContext context{plan, f.config, header, ValueMapping::for_type(VoxelType::kU8, {}, 16)};
  const WorkDirectory work(f.dir / (name + ".work"));
  EXPECT_EQ(work.prepare(build_fingerprint("v.raw", f.reader->info(), f.config, plan), true), 0u);
  struct Stop {};
  auto run_ranks = [&](uint64_t limit) {
    LoopbackHub hub;
    std::vector<std::string> errors(static_cast<std::size_t>(ranks));
    std::vector<std::thread> threads;
    for (int r = 0; r < ranks; ++r) {
      threads.emplace_back([&, r] {
        LoopbackHub::Endpoint endpoint(hub, r);
        uint64_t built = 0;
        try {
          build_rank_levels(*f.reader, context, work, r, &endpoint, [&](const WorkUnit&, bool skipped) {
            if (!skipped && limit && ++built == limit) throw Stop{};
          });
        } catch (const Stop&) {
          // Stopped. Callers stop every rank within its leaf units, before any exchange, so no
          // neighbour is left waiting.
        } catch (const std::exception& e) {
          errors[std::size_t(r)] = e.what();
        }
      });
    }
    for (auto& t : threads) t.join();
    for (int r = 0; r < ranks; ++r) EXPECT_EQ(errors[std::size_t(r)], "") << "rank " << r;
  };
  if (stop_after) run_ranks(stop_after);
  run_ranks(0);
  build_merge_levels(context, work, {});
  const fs::path out = f.dir / (name + ".svxdb");
  {
    DatabaseWriter writer(out, header, true);
    assemble_database(context, work, writer);
    writer.commit();
  }
  work.remove();
  return f.crc_of(out);
}

TEST(LevelBuilds, RanksExchangingHalosGiveTheSameContentAsOneRank) {
  // 96 z at S = 8, N = 2: node layers 1, 2, 3, 6 per depth; 3 ranks share depth 2 evenly and
  // exchange halos while building inner levels (2 and 5 ranks balance best at the leaves).
  struct Case {
    ValueKind kind;
    int n, m, mi;  // mi: inner levels' M (> 0: halos cross the slab boundaries)
  };
  for (const Case c : {Case{ValueKind::kLabel, 2, 2, 2}, Case{ValueKind::kLabel, 2, 1, 1},
                       Case{ValueKind::kLabel, 2, 2, 0}, Case{ValueKind::kIntensity, 2, 2, 2},
                       Case{ValueKind::kIntensity, 2, 0, 1}, Case{ValueKind::kIntensity, 4, 2, 2},
                       Case{ValueKind::kLabel, 4, 1, 1}}) {
    SCOPED_TRACE(std::string(value_kind_name(c.kind)) + " N=" + std::to_string(c.n) + " M=" + std::to_string(c.m) +
                 " inner M=" + std::to_string(c.mi));
    const Fixture f("ranks", {40, 36, 96}, c.kind, c.n, c.m, c.mi);
    if (c.n == 2) {  // N = 4: 3 leaf layers, one per rank — no inner level on the ranks
      const BuildPlan three(make_plan_inputs(f.reader->info(), f.config, 3, 0));
      ASSERT_LT(three.slab_depth(), three.layout().leaf_depth()) << "the slabs must split above the leaves";
    }
    const uint32_t one = f.single("one");
    EXPECT_EQ(multi_rank(f, 2, "two"), one);
    EXPECT_EQ(multi_rank(f, 3, "three"), one);
    EXPECT_EQ(multi_rank(f, 5, "five"), one);
  }
}

TEST(LevelBuilds, ResumingAfterAnInterruptedLeafPhaseGivesTheSameContent) {
  const Fixture f("resume", {40, 36, 96}, ValueKind::kLabel, 2, 2);
  const uint32_t one = f.single("one");
  // Every rank stops after 2 of its leaf units (before any halo exchange, so no rank is left
  // waiting for a neighbour), then the whole rank phase runs again and skips them.
  EXPECT_EQ(multi_rank(f, 2, "two", 2), one);
}

}  // namespace
}  // namespace svx
