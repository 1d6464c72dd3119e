// Checkpoint units (pipeline/unit_file.h) and the work directory that holds them
// (pipeline/work_directory.h): a unit survives a round trip byte for byte, any damage is a
// FormatError naming the file, and a work directory refuses to resume a different build.

#include "pipeline/unit_file.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/durable_file.h"
#include "core/error.h"
#include "pipeline/work_directory.h"
#include "test_volume.h"
#include "tests/support/error_of.h"

namespace svx {
namespace {

namespace fs = std::filesystem;
using svx::testing::fresh_temp_dir;

UnitFile sample_unit() {
  UnitFile u;
  u.unit = WorkUnit{3, 12, 4, 8, 11};
  for (uint32_t x = 8; x < 11; ++x) {
    if (x != 9) {  // node 9 constant: summary only
      std::vector<uint8_t> brick;
      for (uint32_t i = 0; i < 40 + x; ++i) brick.push_back(uint8_t(i * 31 + x));
      u.records.push_back({NodeKey{3, x, 4, 12}, RecordKind::kBrick, brick});
    }
    u.records.push_back(
        {NodeKey{3, x, 4, 12}, RecordKind::kNode, std::vector<uint8_t>(16, uint8_t(x))});
  }
  u.histogram.assign(256, 0);
  u.histogram[0] = 1ull << 40;  // 64-bit counts
  u.histogram[255] = 7;
  u.label_counts = {{0, 1ull << 36}, {701, 3}, {65535, 12}};  // version 2: exact label counts
  return u;
}

void expect_same(const UnitFile& a, const UnitFile& b) {
  EXPECT_EQ(a.unit, b.unit);
  EXPECT_EQ(a.histogram, b.histogram);
  EXPECT_EQ(a.label_counts, b.label_counts);
  ASSERT_EQ(a.records.size(), b.records.size());
  for (std::size_t i = 0; i < a.records.size(); ++i) {
    EXPECT_EQ(a.records[i].key, b.records[i].key) << i;
    EXPECT_EQ(a.records[i].kind, b.records[i].kind) << i;
    EXPECT_EQ(a.records[i].bytes, b.records[i].bytes) << i;
  }
}

// The FormatError that parsing `bytes` as `path` raises (empty when none).
std::string parse_error(const std::vector<uint8_t>& bytes, const std::string& path) {
  return svx::testing::error_of<FormatError>([&] { parse_unit(bytes, path); });
}

TEST(UnitFile, RoundTripsEveryField) {
  const UnitFile u = sample_unit();
  const std::vector<uint8_t> bytes = serialize_unit(u);
  expect_same(parse_unit(bytes, "x.unit"), u);
  EXPECT_EQ(serialize_unit(parse_unit(bytes, "x.unit")), bytes) << "serialisation is deterministic";
  // A unit with no records and no histogram (inner units carry none).
  UnitFile empty;
  empty.unit = WorkUnit{0, 0, 0, 0, 1};
  expect_same(parse_unit(serialize_unit(empty), "e.unit"), empty);
}

TEST(UnitFile, EveryFlippedByteIsCaught) {
  const std::vector<uint8_t> bytes = serialize_unit(sample_unit());
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    std::vector<uint8_t> bad = bytes;
    bad[i] ^= 0x10;
    const std::string what = parse_error(bad, "/work/d3/bad.unit");
    ASSERT_FALSE(what.empty()) << "flipped byte " << i << " went unnoticed";
    EXPECT_NE(what.find("/work/d3/bad.unit"), std::string::npos) << what;
  }
}

TEST(UnitFile, EveryTruncationIsCaught) {
  const std::vector<uint8_t> bytes = serialize_unit(sample_unit());
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    const std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + std::ptrdiff_t(n));
    const std::string what = parse_error(cut, "cut.unit");
    ASSERT_FALSE(what.empty()) << "truncation to " << n << " bytes went unnoticed";
    EXPECT_NE(what.find("cut.unit"), std::string::npos) << what;
  }
}

nlohmann::json fingerprint(int overlap = 2) {
  return {{"input", "v.raw"},
          {"dims", {37, 29, 23}},
          {"overlap", overlap},
          {"block_width", 2},
          {"tile_width", 3}};
}

TEST(WorkDirectory, CommitsLoadsAndReportsDamageBySegmentAndOffset) {
  const fs::path dir = fresh_temp_dir("workdir-units");
  WorkDirectory work(dir / "out.svxdb.work");
  ASSERT_EQ(work.prepare(fingerprint(), false), 0u);
  const UnitFile u = sample_unit();
  EXPECT_FALSE(work.has_unit(u.unit));
  work.commit_unit(u);
  ASSERT_TRUE(work.has_unit(u.unit));
  const fs::path path = dir / "out.svxdb.work" / "segments" / "r0-a1.seg";
  ASSERT_TRUE(fs::exists(path));
  expect_same(work.load_unit(u.unit), u);
  // The record's payload is the unit file's bytes exactly (docs/FORMAT.md §11: 20-byte segment
  // header, 56-byte record header).
  const std::vector<uint8_t> unit_bytes = serialize_unit(u);
  const std::vector<uint8_t> seg = read_whole_file(path);
  ASSERT_EQ(seg.size(), 20 + 56 + unit_bytes.size());
  EXPECT_TRUE(std::equal(unit_bytes.begin(), unit_bytes.end(), seg.begin() + 76));

  auto expect_format_error = [&](const char* what_happened) {
    try {
      work.load_unit(u.unit);
      ADD_FAILURE() << what_happened << ": loaded without complaint";
    } catch (const FormatError& e) {
      EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos)
          << what_happened << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find("d3-z12-y4-x8-11"), std::string::npos)
          << what_happened << ": " << e.what();
    }
  };
  {  // a flipped byte in the middle of the unit
    std::vector<uint8_t> bytes = seg;
    bytes[76 + unit_bytes.size() / 2] ^= 0xFF;
    std::ofstream(path, std::ios::binary | std::ios::trunc)
        .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    expect_format_error("flipped byte");
  }
  fs::resize_file(path, fs::file_size(path) - 5);
  expect_format_error("truncation");

  // A unit never committed: FormatError naming it and the directory.
  try {
    work.load_unit(WorkUnit{3, 0, 0, 0, 1});
    ADD_FAILURE() << "a missing unit was loaded";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("d3-z0-y0-x0-1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not committed"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(WorkDirectory, PrepareResumesTheSameBuildOnly) {
  const fs::path dir = fresh_temp_dir("workdir-prepare");
  WorkDirectory work(dir / "out.svxdb.work");
  EXPECT_EQ(work.prepare(fingerprint(), false), 0u) << "fresh build";
  EXPECT_TRUE(fs::exists(dir / "out.svxdb.work" / "plan.json"));
  const UnitFile u = sample_unit();
  work.commit_unit(u);
  UnitFile v = u;
  v.unit.y = 5;
  work.commit_unit(v);
  EXPECT_EQ(work.prepare(fingerprint(), false), 2u) << "the same build resumes with its units";
  EXPECT_TRUE(work.has_unit(u.unit));

  // A different build: refused, naming the key that changed and both values; units kept.
  try {
    work.prepare(fingerprint(1), false);
    ADD_FAILURE() << "a changed fingerprint was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("overlap: was 2, now 1"), std::string::npos) << what;
    EXPECT_EQ(what.find("block_width"), std::string::npos)
        << "unchanged keys are not listed: " << what;
    EXPECT_NE(what.find("--restart"), std::string::npos) << what;
    EXPECT_NE(what.find((dir / "out.svxdb.work").string()), std::string::npos) << what;
  }
  EXPECT_TRUE(work.has_unit(u.unit)) << "a refused build must not touch the checkpoints";
  nlohmann::json added = fingerprint();
  added["solver"] = "exact";
  try {
    work.prepare(added, false);
    ADD_FAILURE() << "a fingerprint with a new key was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("solver: was absent"), std::string::npos) << e.what();
  }

  // --restart discards the old units and records the new build.
  EXPECT_EQ(work.prepare(fingerprint(1), true), 0u);
  EXPECT_FALSE(work.has_unit(u.unit));
  EXPECT_FALSE(work.has_unit(v.unit));
  EXPECT_EQ(work.prepare(fingerprint(1), false), 0u) << "now the new build is the one recorded";
  EXPECT_THROW(work.prepare(fingerprint(2), false), InputError);

  // A damaged plan.json is reported, not silently replaced.
  std::ofstream(dir / "out.svxdb.work" / "plan.json", std::ios::trunc) << "{ not json";
  try {
    work.prepare(fingerprint(1), false);
    ADD_FAILURE() << "an unreadable plan.json was accepted";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("plan.json"), std::string::npos) << e.what();
  }
  work.remove();
  EXPECT_FALSE(fs::exists(dir / "out.svxdb.work"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace svx
