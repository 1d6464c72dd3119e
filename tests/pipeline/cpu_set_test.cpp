// pipeline/cpu_set.h: masks through bytes, and the scope that moves an arena's threads onto a
// set — also the TBB workers made earlier under a narrower mask (the assembly after a build
// whose ranks were bound to a core each).
#include "pipeline/cpu_set.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <filesystem>
#include <mutex>
#include <thread>
#include <vector>

#include "core/error.h"
#include "tests/support/command.h"

namespace svx {
namespace {

CpuSet only(int cpu) {
  cpu_set_t s;
  CPU_ZERO(&s);
  CPU_SET(cpu, &s);
  return CpuSet::from_bytes(std::string(reinterpret_cast<const char*>(&s), sizeof s));
}

int first_cpu(const CpuSet& s) {
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &s.native())) return c;
  return -1;
}

// Runs enough slow tasks in `arena` that every thread it has takes some; the masks they saw.
std::vector<CpuSet> masks_in(tbb::task_arena& arena) {
  std::mutex m;
  std::vector<CpuSet> seen;
  arena.execute([&] {
    tbb::parallel_for(0, 64, [&](int) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      const std::lock_guard lock(m);
      seen.push_back(CpuSet::of_this_thread());
    });
  });
  return seen;
}

TEST(CpuSet, BytesRoundTripAndUnion) {
  const CpuSet all = CpuSet::of_this_thread();
  ASSERT_GE(all.count(), 1);
  EXPECT_EQ(CpuSet::from_bytes(all.bytes()), all);
  CpuSet u = only(0);
  u.unite(only(3));
  EXPECT_EQ(u.count(), 2);
  EXPECT_THROW(CpuSet::from_bytes("short"), FormatError);
}

TEST(CpuSetScope, WorkersBoundToOneCpuRunOnTheWholeSet) {
  const CpuSet all = CpuSet::of_this_thread();
  if (all.count() < 2) GTEST_SKIP() << "needs 2 CPUs";
  const CpuSet one = only(first_cpu(all));
  std::thread([&] {
    // As in an MPI rank bound to one core: this thread and TBB's workers on that core (TBB makes
    // its workers with the process's mask from its start, which mpirun had narrowed).
    ASSERT_EQ(sched_setaffinity(0, sizeof(cpu_set_t), &one.native()), 0);
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 4);
    tbb::task_arena narrow(4);
    narrow.execute([&] {
      tbb::parallel_for(0, 64, [&](int) {
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        (void)sched_setaffinity(0, sizeof(cpu_set_t), &one.native());
      });
    });
    for (const CpuSet& s : masks_in(narrow)) ASSERT_EQ(s, one);
    {
      tbb::task_arena wide(4);
      const CpuSetScope scope(wide, all);
      EXPECT_EQ(CpuSet::of_this_thread(), all);
      for (const CpuSet& s : masks_in(wide)) EXPECT_EQ(s, all);
    }
    // The caller has its mask back (the workers get theirs as they leave the arena).
    EXPECT_EQ(CpuSet::of_this_thread(), one);
  }).join();
}

// The scope above, each time in a process of its own that ends right after it, as svx-build
// ends after its assembly. oneTBB 2021 (Debian 12's) lost the observer's 40-byte proxy when the
// scope stopped observing while a worker was still in the arena; in the sanitized suite
// (scripts/fuzz.sh) LeakSanitizer then fails that process. The code before the fix failed 5 of
// 72 such processes on the loaded 2-core machine, 0 of 72 since.
TEST(CpuSetScope, ScopesLeaveNoObserverBehind) {
  if (CpuSet::of_this_thread().count() < 2) GTEST_SKIP() << "needs 2 CPUs";
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  for (int run = 0; run < 12; ++run) {
    const testing::CommandResult r = testing::run(
        "'" + self + "' --gtest_filter=CpuSetScope.WorkersBoundToOneCpuRunOnTheWholeSet");
    ASSERT_EQ(r.exit_code, 0) << "process " << run << ":\n" << r.output;
    ASSERT_NE(r.output.find("[  PASSED  ] 1 test"), std::string::npos) << r.output;
  }
}

}  // namespace
}  // namespace svx
