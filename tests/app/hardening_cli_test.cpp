// Bad input and misuse through the programs themselves (issue 14): each a non-zero exit with a
// one-line message naming the file and the problem, and no damage to the input or to another
// build's work.

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "db/database_reader.h"
#include "tests/db/database_test_support.h"
#include "tests/support/command.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;

using svx::testing::CommandResult;
using svx::testing::run;

const std::string kBin = std::string(SVX_BINARY_DIR) + "/app/";
const std::string kData = SVX_TEST_DATA_DIR;

fs::path temp_dir(const std::string& name) {
  return svx::testing::fresh_temp_dir("harden-" + name);
}

std::vector<char> read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_all(const fs::path& p, const std::vector<char>& bytes) {
  std::ofstream(p, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

// One line: the message, no stack of errors.
void expect_one_line(const CommandResult& r) {
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
}

TEST(Hardening, OutputEqualToTheInputIsRefusedAndTheInputKept) {
  const fs::path dir = temp_dir("alias");
  fs::copy_file(kData + "/bonsai.nii.gz", dir / "x.nii.gz");
  const auto before = read_all(dir / "x.nii.gz");
  for (const std::string& out : {std::string("x.nii.gz"), std::string("./x.nii.gz")}) {
    const CommandResult r = run("cd " + dir.string() + " && " + kBin + "svx-build x.nii.gz -q -o " +
                                out + " --overwrite");
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("is the input file"), std::string::npos) << r.output;
    expect_one_line(r);
  }
  EXPECT_EQ(read_all(dir / "x.nii.gz"), before);
}

TEST(Hardening, OutputThatIsADirectoryIsRefusedUpFront) {
  const fs::path dir = temp_dir("dir-out");
  fs::create_directories(dir / "out.svxdb");
  const CommandResult r =
      run(kBin + "svx-build " + kData + "/bonsai.nii.gz -q -o " + (dir / "out.svxdb").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("is a directory"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out.svxdb.work"));
}

TEST(Hardening, ASecondBuildOntoTheSameOutputIsToldAnotherBuildIsWriting) {
  const fs::path dir = temp_dir("lock");
  const std::string out = (dir / "o.svxdb").string();
  // flock(1) holds the lock as a running build would.
  const CommandResult r =
      run("flock " + out + ".lock " + kBin + "svx-build " + kData + "/bonsai.nii.gz -q -o " + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("another build is writing"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "o.svxdb.work"));
  // Free again: the build runs.
  EXPECT_EQ(run(kBin + "svx-build " + kData + "/bonsai.nii.gz -q -o " + out).exit_code, 0);
  EXPECT_FALSE(fs::exists(out + ".lock"));
}

TEST(Hardening, CorruptOrTruncatedGzipInputFailsTheBuildNamingTheFile) {
  const fs::path dir = temp_dir("gzip");
  const auto good = read_all(kData + "/bonsai.nii.gz");
  auto flipped = good;
  flipped[flipped.size() - 6] ^= 0x01;  // the CRC-32 of the trailer
  write_all(dir / "crc.nii.gz", flipped);
  write_all(dir / "cut.nii.gz", std::vector<char>(good.begin(), good.end() - 3));
  for (const char* name : {"crc.nii.gz", "cut.nii.gz"}) {
    const fs::path in = dir / name;
    const CommandResult r =
        run(kBin + "svx-build " + in.string() + " -q -o " + (dir / "o.svxdb").string());
    EXPECT_EQ(r.exit_code, 1) << name;
    EXPECT_NE(r.output.find(in.string()), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "o.svxdb"));
    expect_one_line(r);
  }
}

TEST(Hardening, StatsOfAnAllNanVolumeSayThereAreNoValues) {
  const fs::path dir = temp_dir("nan");
  std::vector<float> nan(4 * 4 * 4, std::nanf(""));
  std::ofstream(dir / "n.raw", std::ios::binary)
      .write(reinterpret_cast<const char*>(nan.data()), std::streamsize(nan.size() * 4));
  std::ofstream(dir / "n.raw.toml") << "dims = [4, 4, 4]\ntype = \"f32\"\n";
  const CommandResult r = run(kBin + "svx info " + (dir / "n.raw").string() + " --stats --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  EXPECT_TRUE(j["stats"]["min"].is_null());
  EXPECT_TRUE(j["stats"]["max"].is_null());
  EXPECT_EQ(j["stats"]["nan_voxels"], 64);
  const CommandResult text = run(kBin + "svx info " + (dir / "n.raw").string() + " --stats");
  EXPECT_NE(text.output.find("all 64 voxels are NaN"), std::string::npos) << text.output;
  EXPECT_EQ(text.output.find("inf"), std::string::npos) << text.output;
}

TEST(Hardening, AFailedBuildsCheckpointsDoNotBlockAnOverwriteOfAnotherInput) {
  const fs::path dir = temp_dir("stale");
  const std::string out = (dir / "o.svxdb").string();
  // A build that failed mid-decode: its checkpoint directory stays.
  const auto good = read_all(kData + "/bonsai.nii.gz");
  write_all(dir / "cut.nii.gz", std::vector<char>(good.begin(), good.end() - 3));
  EXPECT_EQ(run(kBin + "svx-build " + (dir / "cut.nii.gz").string() + " -q -o " + out).exit_code,
            1);
  fs::create_directories(out + ".work/units");
  std::ofstream(out + ".work/plan.json") << "{\"input\": \"another\"}\n";
  const CommandResult r =
      run(kBin + "svx-build " + kData + "/torsoLabel.nii.gz --kind label -q --overwrite -o " + out);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(run(kBin + "svx info " + out + " --verify").exit_code, 0);
  EXPECT_FALSE(fs::exists(out + ".work"));
  // A finished build's leftovers (a kill right after the final rename): cleaned on the rerun.
  fs::create_directories(out + ".work/units/d1");
  const CommandResult again =
      run(kBin + "svx-build " + kData + "/torsoLabel.nii.gz --kind label -o " + out);
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_NE(again.output.find("already exists"), std::string::npos) << again.output;
  EXPECT_FALSE(fs::exists(out + ".work"));
}

// A work directory of an older layout (one file per unit, plan.json without "work_layout"):
// refused with one line naming it, the versions and --restart, its files untouched; --restart
// discards it and builds.
TEST(Hardening, AWorkDirectoryOfAnOlderLayoutIsRefusedNeverHalfRead) {
  const fs::path dir = temp_dir("old-layout");
  const std::string out = (dir / "o.svxdb").string();
  fs::create_directories(out + ".work/units/d0");
  std::ofstream(out + ".work/plan.json") << "{\"input\": \"" << kData << "/torsoLabel.nii.gz\"}\n";
  std::ofstream(out + ".work/units/d0/d0-z0-y0-x0-1.unit") << "SVXU";
  const std::string build =
      kBin + "svx-build " + kData + "/torsoLabel.nii.gz --kind label -q -o " + out;
  const CommandResult r = run(build);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(
      r.output.find(out + ".work: work directory of layout version 1, this svx reads version"),
      std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("older svx"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--restart"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(out + ".work/units/d0/d0-z0-y0-x0-1.unit"));
  EXPECT_FALSE(fs::exists(out));
  const CommandResult restarted = run(build + " --restart");
  EXPECT_EQ(restarted.exit_code, 0) << restarted.output;
  EXPECT_EQ(run(kBin + "svx info " + out + " --verify").exit_code, 0);
  EXPECT_FALSE(fs::exists(out + ".work"));
}

// svx-render over a database whose brick records are corrupt: exit 1, each broken brick named
// once however many frames and repeats draw it (it was named again on every --repeat), and a
// summary line.
TEST(Hardening, RenderNamesEachCorruptBrickOnce) {
  const fs::path dir = temp_dir("render-corrupt");
  const std::string db = (dir / "b.svxdb").string();
  ASSERT_EQ(run(kBin + "svx-build " + kData + "/bonsai.nii.gz -q -o " + db).exit_code, 0);
  uint32_t leaf = 0;
  {
    const svx::DatabaseReader reader(db);
    leaf = reader.header().depth_count - 1;
  }
  int corrupted = 0;
  for (uint32_t d = 1; d <= leaf; ++d)
    for (uint32_t z = 0; z < (1u << d); ++z)
      for (uint32_t y = 0; y < (1u << d); ++y)
        for (uint32_t x = 0; x < (1u << d); ++x) {
          const auto key = svx::test::brick_key(svx::NodeKey{d, x, y, z});
          if (svx::test::raw_record(db, key).empty()) continue;
          svx::test::edit_record(db, key, [](std::vector<uint8_t>& r) {
            r[r.size() / 2] ^= 0x40;
            return true;
          });
          ++corrupted;
        }
  ASSERT_GT(corrupted, 0);
  const CommandResult r = run(kBin + "svx-render -d " + db +
                              " --width 96 --height 96 --repeat 3 -o " + (dir / "x.png").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  std::size_t named = 0, lines = 0;
  for (std::size_t at = r.output.find(": frame 0: brick d"); at != std::string::npos;
       at = r.output.find(": frame 0: brick d", at + 1))
    ++named;
  for (std::size_t at = r.output.find("svx-render: error:"); at != std::string::npos;
       at = r.output.find("svx-render: error:", at + 1))
    ++lines;
  EXPECT_GT(named, 0u) << r.output;
  EXPECT_LE(named, std::size_t(corrupted)) << r.output;
  EXPECT_NE(r.output.find("3 of 3 frames drew bricks whose record is corrupt"), std::string::npos)
      << r.output;
  // The names once each, at most one "more broken bricks" line, and the summary.
  EXPECT_LE(lines, named + 2) << r.output;
  fs::remove_all(dir);
}

}  // namespace
