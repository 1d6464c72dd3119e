// The work directory's segments (pipeline/work_directory.h, docs/FORMAT.md §11): a unit is
// committed exactly when its record is complete and intact, whatever instant a crash cuts the
// segment at; duplicates are harmless (the first intact record wins); ranks see each other's
// units after a refresh; and the number of files does not grow with the number of units.

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/durable_file.h"
#include "core/error.h"
#include "pipeline/work_directory.h"
#include "test_volume.h"

namespace svx {
namespace {

namespace fs = std::filesystem;
using svx::testing::fresh_temp_dir;

const nlohmann::json kPlan = {{"input", "v.raw"}, {"tile_width", 4}};

UnitFile unit_of(int64_t y, uint8_t fill = 7) {
  UnitFile u;
  u.unit = WorkUnit{2, 1, y, 0, 4};
  for (uint32_t x = 0; x < 4; ++x) {
    u.records.push_back(UnitRecord{NodeKey{2, x, uint32_t(y), 1}, RecordKind::kNode,
                                   std::vector<uint8_t>(12 + x, uint8_t(fill + x))});
  }
  return u;
}

std::size_t files_under(const fs::path& root) {
  std::size_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(root)) n += e.is_regular_file() ? 1 : 0;
  return n;
}

// A crash may cut a segment at any byte: every cut keeps exactly the records complete before it
// (the torn one is built again), and a resumed run commits the rest into a segment of its own.
TEST(WorkSegments, ATornTailIsIgnoredAtEveryCutAndItsUnitBuiltAgain) {
  const fs::path dir = fresh_temp_dir("segments-torn");
  const fs::path root = dir / "out.svxdb.work";
  std::vector<uint64_t> ends;        // segment size after each record
  std::vector<uint8_t> full, index;  // as run 1 left them
  {
    WorkDirectory work(root);
    ASSERT_EQ(work.prepare(kPlan, false), 0u);
    for (int64_t y = 0; y < 3; ++y) {
      work.commit_unit(unit_of(y));
      ends.push_back(fs::file_size(root / "segments" / "r0-a1.seg"));
    }
    full = read_whole_file(root / "segments" / "r0-a1.seg");
    index = read_whole_file(root / "index");
  }
  // Every byte of the segment header and the first record, and around every record's end; a
  // sample in between (each cut costs a few fsyncs).
  std::vector<std::size_t> cuts;
  for (std::size_t cut = 0; cut <= full.size(); ++cut) {
    bool near_end = false;
    for (uint64_t e : ends) near_end |= cut + 2 >= e && cut <= e + 2;
    if (cut <= ends[0] || near_end || cut % 13 == 0) cuts.push_back(cut);
  }
  for (const std::size_t cut : cuts) {
    SCOPED_TRACE("cut at byte " + std::to_string(cut));
    fs::remove_all(root / "segments");
    fs::create_directories(root / "segments");
    write_file_atomically(root / "segments" / "r0-a1.seg", std::span(full).first(cut));
    write_file_atomically(root / "index", index);
    WorkDirectory work(root);
    std::vector<std::string> notes;
    const std::size_t kept =
        std::size_t(std::count_if(ends.begin(), ends.end(), [&](uint64_t e) { return e <= cut; }));
    ASSERT_EQ(work.prepare(kPlan, false, false, &notes), kept);
    // Cut inside the 20-byte segment header or inside a record: one note; at a boundary, none.
    const bool torn =
        cut > 0 && std::find(ends.begin(), ends.end(), cut) == ends.end() && cut != 20;
    ASSERT_EQ(notes.size(), torn ? 1u : 0u);
    if (torn) {
      EXPECT_NE(notes[0].find("torn"), std::string::npos) << notes[0];
    }
    for (int64_t y = 0; y < 3; ++y) {
      ASSERT_EQ(work.has_unit(unit_of(y).unit), std::size_t(y) < kept);
      if (!work.has_unit(unit_of(y).unit)) work.commit_unit(unit_of(y));
    }
    if (cut == full.size() - 1) {
      // The resumed run wrote the torn unit into its own segment, never after the torn tail.
      EXPECT_EQ(fs::file_size(root / "segments" / "r0-a1.seg"), cut);
      EXPECT_TRUE(fs::exists(root / "segments" / "r0-a2.seg"));
    }
    WorkDirectory again(root);
    ASSERT_EQ(again.prepare(kPlan, false), 3u);
    for (int64_t y = 0; y < 3; ++y) EXPECT_EQ(again.load_unit(unit_of(y).unit).records.size(), 4u);
  }
  fs::remove_all(dir);
}

// Two records of one unit (a unit rebuilt after a kill, two ranks, two runs): the first intact
// one in (attempt, rank, offset) order is taken, the others counted and ignored.
TEST(WorkSegments, DuplicateRecordsAreHarmlessTheFirstWins) {
  const fs::path dir = fresh_temp_dir("segments-dup");
  const fs::path root = dir / "out.svxdb.work";
  {
    WorkDirectory rank0(root);
    ASSERT_EQ(rank0.prepare(kPlan, false), 0u);
    WorkDirectory rank1(root);
    rank1.attach(1);
    rank1.commit_unit(unit_of(0, 50));  // rank 1 first in time
    rank0.commit_unit(unit_of(0, 10));  // rank 0 wins in key order
    rank0.commit_unit(unit_of(0, 11));  // a later record in the same segment
    rank1.commit_unit(unit_of(1, 60));
  }
  WorkDirectory work(root);
  ASSERT_EQ(work.prepare(kPlan, false), 2u);
  EXPECT_EQ(work.inspect().duplicates, 2u);
  EXPECT_EQ(work.load_unit(unit_of(0).unit).records[0].bytes[0], 10);
  work.commit_unit(unit_of(1, 70));  // attempt 2: attempt 1's record stays first
  WorkDirectory resumed(root);
  ASSERT_EQ(resumed.prepare(kPlan, false), 2u);
  EXPECT_EQ(resumed.load_unit(unit_of(1).unit).records[0].bytes[0], 60);
  fs::remove_all(dir);
}

// Within a run, a rank sees the units the others committed once it refreshes (after a barrier),
// reading them from their segments.
TEST(WorkSegments, RanksSeeEachOthersUnitsAfterARefresh) {
  const fs::path dir = fresh_temp_dir("segments-ranks");
  const fs::path root = dir / "out.svxdb.work";
  WorkDirectory rank0(root);
  ASSERT_EQ(rank0.prepare(kPlan, false), 0u);
  WorkDirectory rank1(root);
  rank1.attach(1);
  rank1.commit_unit(unit_of(3, 33));
  EXPECT_FALSE(rank0.has_unit(unit_of(3).unit));
  rank0.refresh();
  ASSERT_TRUE(rank0.has_unit(unit_of(3).unit));
  EXPECT_EQ(rank0.load_unit(unit_of(3).unit).records[0].bytes[0], 33);
  rank1.commit_unit(unit_of(4, 44));
  rank0.refresh();  // walks on from where it stopped
  EXPECT_EQ(rank0.load_unit(unit_of(4).unit).records[0].bytes[0], 44);
  EXPECT_EQ(rank0.committed_units(), 2u);
  fs::remove_all(dir);
}

// The files of a work directory: plan.json, index, one segment per rank that committed — not
// one per unit.
TEST(WorkSegments, TheFileCountDoesNotGrowWithTheUnitCount) {
  const fs::path dir = fresh_temp_dir("segments-count");
  const fs::path root = dir / "out.svxdb.work";
  for (const int64_t units : {1, 10, 500}) {
    WorkDirectory rank0(root);
    ASSERT_EQ(rank0.prepare(kPlan, true), 0u);
    WorkDirectory rank1(root);
    rank1.attach(1);
    for (int64_t y = 0; y < units; ++y) (y % 2 ? rank1 : rank0).commit_unit(unit_of(y));
    EXPECT_EQ(files_under(root), units == 1 ? 3u : 4u) << units << " units";
    rank0.refresh();
    EXPECT_EQ(rank0.committed_units(), std::size_t(units));
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace svx
