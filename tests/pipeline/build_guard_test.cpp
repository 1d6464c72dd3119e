// What keeps one build from hurting another or its own input (issue 14): the build lock
// (pipeline/build_lock.h), the output path checks (pipeline/output_guard.h) and the work
// directory's handling of damaged, orphaned and finished checkpoints (pipeline/work_directory.h).

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "core/durable_file.h"
#include "core/error.h"
#include "pipeline/build_lock.h"
#include "pipeline/output_guard.h"
#include "pipeline/unit_file.h"
#include "pipeline/work_directory.h"
#include "test_volume.h"
#include "tests/support/error_of.h"

namespace svx {
namespace {

using svx::testing::error_of;

namespace fs = std::filesystem;
using svx::testing::fresh_temp_dir;

void touch(const fs::path& p, const std::string& text = "x") {
  std::ofstream(p) << text;
}

TEST(BuildLock, OneHolderAtATimeAndTheHolderIsNamed) {
  const fs::path dir = fresh_temp_dir("lock");
  const fs::path lock_path = dir / "out.svxdb.lock";
  {
    BuildLock first(lock_path);
    EXPECT_TRUE(fs::exists(lock_path));
    // A second build (here a child process: flock is per open file) is refused at once.
    const pid_t child = ::fork();
    if (child == 0) {
      const std::string e = error_of<Error>([&] { BuildLock second(lock_path); });
      const bool ok = e.find("another build is writing") != std::string::npos &&
                      e.find("pid " + std::to_string(::getppid())) != std::string::npos;
      ::_exit(ok ? 0 : 1);
    }
    int status = 0;
    ::waitpid(child, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  EXPECT_FALSE(fs::exists(lock_path));  // released and removed
}

TEST(BuildLock, AStaleLockOfADeadProcessIsTakenOver) {
  const fs::path dir = fresh_temp_dir("stale-lock");
  const fs::path lock_path = dir / "out.svxdb.lock";
  // A lock file left by a killed build: its holder no longer runs, no flock is held.
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  touch(lock_path, std::string(host) + " " + std::to_string(child) + " 1700000000\n");
  BuildLock lock(lock_path);
  EXPECT_NE(lock.replaced_stale_holder().find(std::to_string(child)), std::string::npos);
  std::ifstream in(lock_path);
  std::string h, pid;
  in >> h >> pid;
  EXPECT_EQ(pid, std::to_string(::getpid()));
}

TEST(OutputGuard, RefusesAnOutputThatIsOrAliasesAnInput) {
  const fs::path dir = fresh_temp_dir("alias");
  const fs::path input = dir / "x.nii";
  touch(input);
  const std::vector<std::string> inputs{input.string()};
  EXPECT_NE(error_of<Error>([&] { check_output_path(input, inputs); }).find("is the input file"),
            std::string::npos);
  EXPECT_NE(error_of<Error>([&] { check_output_path(dir / "." / "x.nii", inputs); }).find("input"),
            std::string::npos);
  fs::create_hard_link(input, dir / "hard.svxdb");
  EXPECT_NE(error_of<Error>([&] { check_output_path(dir / "hard.svxdb", inputs); }).find("input"),
            std::string::npos);
  fs::create_symlink(input, dir / "soft.svxdb");
  EXPECT_NE(error_of<Error>([&] { check_output_path(dir / "soft.svxdb", inputs); }).find("input"),
            std::string::npos);
  // The lock or the partial database would be the input.
  touch(dir / "y.svxdb.partial");
  EXPECT_NE(error_of<Error>([&] {
              check_output_path(dir / "y.svxdb", {(dir / "y.svxdb.partial").string()});
            }).find("y.svxdb.partial"),
            std::string::npos);
  // An input inside the work directory, which --restart and the final cleanup remove.
  fs::create_directories(dir / "z.svxdb.work");
  touch(dir / "z.svxdb.work" / "in.raw");
  EXPECT_NE(error_of<Error>([&] {
              check_output_path(dir / "z.svxdb", {(dir / "z.svxdb.work/in.raw").string()});
            }).find("inside the work directory"),
            std::string::npos);
  EXPECT_NE(error_of<Error>([&] { check_output_path(dir, inputs); }).find("is a directory"),
            std::string::npos);
  EXPECT_EQ(error_of<Error>([&] { check_output_path(dir / "fine.svxdb", inputs); }), "");
}

// Flips one byte of `unit`'s record payload in its segment.
void damage_unit(const WorkDirectory& work, const WorkUnit& unit) {
  const WorkInspection found = work.inspect();
  for (const WorkInspection::Unit& u : found.units) {
    if (!(u.unit == unit)) continue;
    const fs::path path = work.root() / "segments" / found.segments[u.segment].file;
    std::vector<uint8_t> bytes = read_whole_file(path);
    bytes[std::size_t(u.offset + 56 + u.length / 2)] ^= 0x40;
    write_file_atomically(path, bytes);
    return;
  }
  ADD_FAILURE() << "no record of " << to_string(unit);
}

TEST(WorkDirectoryRecovery, DamagedUnitsAreNotTakenAndOrphansDiscarded) {
  const fs::path dir = fresh_temp_dir("damaged");
  WorkDirectory work(dir / "out.svxdb.work");
  const nlohmann::json fp = {{"input", "a"}};
  ASSERT_EQ(work.prepare(fp, false), 0u);
  std::vector<WorkUnit> units{{2, 0, 0, 0, 2}, {2, 0, 1, 0, 2}, {2, 1, 0, 0, 2}};
  for (const WorkUnit& u : units) work.commit_unit(UnitFile{u, {}, {}, {}});
  // Damage the first unit (a flipped byte): the records after it still count.
  damage_unit(work, units[0]);
  std::vector<std::string> notes;
  EXPECT_EQ(work.prepare(fp, false, false, &notes), 2u);
  EXPECT_FALSE(work.has_unit(units[0]));  // to be built again
  EXPECT_TRUE(work.has_unit(units[1]));
  EXPECT_TRUE(work.has_unit(units[2]));
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("checksum"), std::string::npos) << notes[0];
  EXPECT_NE(notes[0].find(to_string(units[0])), std::string::npos) << notes[0];

  // A different build: refused without --restart/--overwrite; --overwrite discards it.
  const nlohmann::json other = {{"input", "b"}};
  EXPECT_NE(error_of<Error>([&] { work.prepare(other, false); }).find("different build"),
            std::string::npos);
  EXPECT_EQ(work.prepare(other, false, /*discard_other_build=*/true), 0u);
  EXPECT_FALSE(work.has_unit(units[1]));
  // The same build with --overwrite resumes.
  work.commit_unit(UnitFile{units[1], {}, {}, {}});
  EXPECT_EQ(work.prepare(other, false, true), 1u);

  // Units without their plan.json (a half-removed directory) are not resumed.
  fs::remove(work.root() / "plan.json");
  EXPECT_EQ(work.prepare(fp, false), 0u);
  EXPECT_FALSE(work.has_unit(units[1]));
}

// A work directory of an older layout (plan.json without "work_layout", as svx wrote it before
// the key existed) or of a newer one is refused naming the directory, both versions and
// --restart; its files are left as they were; --restart discards them.
TEST(WorkDirectoryRecovery, AnotherLayoutIsRefusedNeverRead) {
  const fs::path dir = fresh_temp_dir("old-layout");
  WorkDirectory work(dir / "out.svxdb.work");
  const nlohmann::json fp = {{"input", "a"}};
  ASSERT_EQ(work.prepare(fp, false), 0u);
  const WorkUnit unit{2, 0, 0, 0, 2};
  work.commit_unit(UnitFile{unit, {}, {}, {}});
  // A unit file of layout 1 and 2 (units/d<depth>/<unit>.unit): never read, kept when refused.
  const fs::path legacy = work.root() / "units" / "d2" / "d2-z0-y0-x0-2.unit";
  fs::create_directories(legacy.parent_path());
  write_file_atomically(legacy, serialize_unit(UnitFile{unit, {}, {}, {}}));
  for (const int version : {1, 2, kWorkLayoutVersion + 1}) {
    nlohmann::json old = fp;  // the same build otherwise
    if (version != 1) old["work_layout"] = version;
    const std::string text = old.dump(2) + "\n";
    write_file_atomically(work.root() / "plan.json",
                          std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
    const std::string what = error_of<Error>([&] { work.prepare(fp, false); });
    EXPECT_NE(what.find(work.root().string()), std::string::npos) << what;
    EXPECT_NE(what.find(fmt::format("layout version {}", version)), std::string::npos) << what;
    EXPECT_NE(what.find(fmt::format("reads version {} only", kWorkLayoutVersion)),
              std::string::npos)
        << what;
    EXPECT_NE(what.find(version < kWorkLayoutVersion ? "older svx" : "newer svx"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("--restart"), std::string::npos) << what;
    EXPECT_TRUE(work.has_unit(unit)) << "a refused directory was touched";
    EXPECT_TRUE(fs::exists(legacy));
    EXPECT_TRUE(fs::exists(work.root() / "segments" / "r0-a1.seg"));
    EXPECT_EQ(read_whole_file(work.root() / "plan.json").size(), text.size());
  }
  EXPECT_EQ(work.prepare(fp, /*restart=*/true), 0u);
  EXPECT_FALSE(work.has_unit(unit));
  EXPECT_FALSE(fs::exists(work.root() / "units"));
  EXPECT_EQ(work.prepare(fp, false), 0u);  // the rewritten plan.json is of this layout
}

TEST(WorkDirectoryRecovery, AFinishedBuildsLeftoversAreRemovedAnInterruptedRebuildKept) {
  const fs::path dir = fresh_temp_dir("leftovers");
  const fs::path output = dir / "out.svxdb";
  WorkDirectory work(dir / "out.svxdb.work");
  work.prepare({{"input", "a"}}, false);
  touch(output);  // committed after the plan was written
  fs::last_write_time(work.root() / "plan.json",
                      fs::last_write_time(output) - std::chrono::seconds(5));
  EXPECT_TRUE(work.remove_if_finished(output));
  EXPECT_FALSE(fs::exists(work.root()));
  // A plan newer than the database: an --overwrite rebuild in progress, kept for its resume.
  work.prepare({{"input", "b"}}, false);
  fs::last_write_time(work.root() / "plan.json",
                      fs::last_write_time(output) + std::chrono::seconds(5));
  EXPECT_FALSE(work.remove_if_finished(output));
  EXPECT_TRUE(fs::exists(work.root() / "plan.json"));
  // No database: nothing is a leftover.
  fs::remove(output);
  EXPECT_FALSE(work.remove_if_finished(output));
}

}  // namespace
}  // namespace svx
