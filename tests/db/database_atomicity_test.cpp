// A database exists under its final name only once complete: the writer builds
// "<path>.partial", commit() renames it, and an abandoned or failed build leaves nothing.

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>

#include "core/error.h"
#include "db/database_reader.h"
#include "db/database_writer.h"
#include "tests/db/database_test_support.h"

namespace svx {
namespace {

namespace fs = std::filesystem;

class DatabaseAtomicity : public test::ScratchDir {
 protected:
  fs::path partial(const fs::path& p) const { return fs::path(p.string() + ".partial"); }
};

TEST_F(DatabaseAtomicity, PartialUntilCommit) {
  const auto path = file("a.svxdb");
  DatabaseWriter writer(path, test::make_header(Reconstruction::kSplit, 8), false);
  writer.put_split_brick({0, 0, 0, 0}, test::random_split_brick(8, 8, 1));
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(fs::exists(partial(path)));
  writer.commit();
  EXPECT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(partial(path)));
  EXPECT_EQ(*DatabaseReader(path).split_brick({0, 0, 0, 0}), test::random_split_brick(8, 8, 1));
  // A committed writer accepts nothing more.
  EXPECT_THROW(writer.put_node({0, 0, 0, 0}, NodeSummary{}), Error);
  EXPECT_THROW(writer.commit(), Error);
}

TEST_F(DatabaseAtomicity, AbandonedWriterLeavesNothing) {
  const auto path = file("b.svxdb");
  {
    DatabaseWriter writer(path, test::make_header(Reconstruction::kSplit, 8), false);
    writer.put_split_brick({0, 0, 0, 0}, test::random_split_brick(8, 8, 1));
    ASSERT_TRUE(fs::exists(partial(path)));
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(partial(path)));
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(DatabaseAtomicity, RefusesToOverwriteUnlessAsked) {
  const auto path = file("c.svxdb");
  {
    DatabaseWriter writer(path, test::make_header(Reconstruction::kSplit, 8), false);
    writer.put_split_brick({0, 0, 0, 0}, test::random_split_brick(8, 8, 1));
    writer.commit();
  }
  try {
    DatabaseWriter writer(path, test::make_header(Reconstruction::kSplit, 8), false);
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(partial(path)));
  // The old database is intact…
  EXPECT_EQ(*DatabaseReader(path).split_brick({0, 0, 0, 0}), test::random_split_brick(8, 8, 1));
  {
    DatabaseWriter writer(path, test::make_header(Reconstruction::kSplit, 8), true);
    writer.put_split_brick({0, 0, 0, 0}, test::random_split_brick(8, 8, 2));
    // …and stays readable while its replacement is being built.
    EXPECT_EQ(*DatabaseReader(path).split_brick({0, 0, 0, 0}), test::random_split_brick(8, 8, 1));
    writer.commit();
  }
  EXPECT_EQ(*DatabaseReader(path).split_brick({0, 0, 0, 0}), test::random_split_brick(8, 8, 2));
}

TEST_F(DatabaseAtomicity, StalePartialIsReplaced) {
  const auto path = file("d.svxdb");
  {
    std::FILE* f = std::fopen(partial(path).c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("left over by a crashed run", f);
    std::fclose(f);
  }
  DatabaseWriter writer(path, test::make_header(Reconstruction::kSplit, 8), false);
  writer.put_split_brick({0, 0, 0, 0}, test::random_split_brick(8, 8, 3));
  writer.commit();
  EXPECT_EQ(*DatabaseReader(path).split_brick({0, 0, 0, 0}), test::random_split_brick(8, 8, 3));
}

TEST_F(DatabaseAtomicity, ReaderRefusesPartialFile) {
  const auto path = file("e.svxdb");
  DatabaseWriter writer(path, test::make_header(Reconstruction::kSplit, 8), false);
  writer.put_split_brick({0, 0, 0, 0}, test::random_split_brick(8, 8, 1));
  // Nothing is on disk for certain before a sync, so the partial file may not even be a
  // valid btree yet; either way it must not be mistaken for a database.
  EXPECT_THROW(DatabaseReader{partial(path)}, Error);
  EXPECT_THROW(DatabaseReader{path}, IoError);  // no such file
}

// Disk full, simulated with RLIMIT_FSIZE in a child process (SIGXFSZ ignored, so writes past
// the limit fail with EFBIG instead of killing it): the writer must throw IoError naming the
// file and leave neither the final nor the partial file behind.
TEST_F(DatabaseAtomicity, WriteFailureIsIoErrorAndLeavesNothing) {
  const auto path = file("full.svxdb");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{256 * 1024, 256 * 1024};
    if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) ::_exit(10);
    int code = 11;  // no error at all
    try {
      DatabaseWriter writer(path, test::make_header(Reconstruction::kSplit, 16, 32, 2), false);
      for (const auto& k : test::all_keys(2)) {
        writer.put_split_brick(k,
                               test::random_split_brick(32, 16, test::key_seed(k)));  // 2.3 MB raw
      }
      writer.commit();
    } catch (const IoError& e) {
      code = std::string(e.what()).find(path.string()) != std::string::npos ? 0 : 12;
    } catch (...) {
      code = 13;
    }
    if (fs::exists(path) || fs::exists(partial(path))) code = 14;
    ::_exit(code);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "child died with signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 0) << "10 setrlimit, 11 no error, 12 message lacks the path, "
                                       "13 wrong exception type, 14 files left behind";
  EXPECT_FALSE(fs::exists(path));
}

}  // namespace
}  // namespace svx
