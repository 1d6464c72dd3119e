// Several readers at once: child processes (the renderer and `svx info` on one file) and
// threads sharing one DatabaseReader, each reading every brick and checking its content.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <thread>
#include <vector>

#include "db/database_reader.h"
#include "db/database_writer.h"
#include "tests/db/database_test_support.h"

namespace svx {
namespace {

constexpr int kSize = 16;
constexpr int kBits = 16;
constexpr int kDepths = 3;

class DatabaseConcurrency : public test::ScratchDir {
 protected:
  void SetUp() override {
    ScratchDir::SetUp();
    path_ = file("shared.svxdb");
    DatabaseWriter writer(path_, test::make_header(Reconstruction::kSplit, kBits, kSize, kDepths),
                          false);
    for (const auto& k : test::all_keys(kDepths)) {
      writer.put_split_brick(k, test::random_split_brick(kSize, kBits, test::key_seed(k)));
      NodeSummary s;
      s.split_count = test::key_seed(k);
      writer.put_node(k, s);
    }
    writer.commit();
  }

  // Number of bricks or summaries that are missing or differ; `offset` varies the visiting
  // order so that readers do not march in lockstep.
  static int count_mismatches(const DatabaseReader& reader, std::size_t offset) {
    const auto keys = test::all_keys(kDepths);
    int bad = 0;
    for (std::size_t i = 0; i < keys.size(); ++i) {
      const auto& k = keys[(i + offset) % keys.size()];
      const auto brick = reader.split_brick(k);
      if (!brick || *brick != test::random_split_brick(kSize, kBits, test::key_seed(k))) ++bad;
      const auto node = reader.node(k);
      if (!node || node->split_count != test::key_seed(k)) ++bad;
    }
    return bad;
  }

  std::filesystem::path path_;
};

TEST_F(DatabaseConcurrency, ProcessesAndThreadsReadAtOnce) {
  // Fork before any thread exists in this process.
  std::vector<pid_t> children;
  for (int c = 0; c < 3; ++c) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      int code = 0;
      try {
        DatabaseReader reader(path_);  // each process opens its own handle
        for (int round = 0; round < 3 && code == 0; ++round) {
          code = count_mismatches(reader, std::size_t(c * 17 + round)) == 0 ? 0 : 1;
        }
      } catch (...) {
        code = 2;
      }
      ::_exit(code);
    }
    children.push_back(pid);
  }

  // Meanwhile threads of this process share one reader (a DB_THREAD handle).
  DatabaseReader shared(path_);
  std::atomic<int> thread_mismatches{0};
  std::atomic<int> thread_errors{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      try {
        for (int round = 0; round < 2; ++round) {
          thread_mismatches += count_mismatches(shared, std::size_t(t * 29 + round));
        }
        int visited = 0;
        shared.for_each_node([&](const NodeKey&, const NodeSummary&) { ++visited; });
        if (visited != int(test::all_keys(kDepths).size())) ++thread_mismatches;
      } catch (...) {
        ++thread_errors;
      }
    });
  }
  // And one more reader handle per thread-group in the same process.
  std::thread second([&] {
    try {
      DatabaseReader own(path_);
      thread_mismatches += count_mismatches(own, 5);
    } catch (...) {
      ++thread_errors;
    }
  });
  for (auto& t : threads) t.join();
  second.join();
  EXPECT_EQ(thread_mismatches.load(), 0);
  EXPECT_EQ(thread_errors.load(), 0);

  for (pid_t pid : children) {
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0) << "1 = content mismatch, 2 = exception";
  }
}

}  // namespace
}  // namespace svx
