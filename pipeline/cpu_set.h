#pragma once
// The CPUs a thread may run on (its affinity mask), as bytes a Transport can carry, and a scope
// that moves a phase's threads onto another set. The build's last phase uses it: the assembly
// runs on rank 0 alone once every rank is done, so it takes the CPUs of every rank on rank 0's
// node instead of rank 0's own (merge/build_driver.cpp; docs/SCALING.md, "The assembly on the
// node's cores").

#include <sched.h>
#include <tbb/task_arena.h>
#include <tbb/task_scheduler_observer.h>

#include <atomic>
#include <string>

namespace svx {

class CpuSet {
 public:
  // The calling thread's mask (sched_getaffinity).
  static CpuSet of_this_thread();
  // FormatError when `bytes` are not the size of a mask.
  static CpuSet from_bytes(const std::string& bytes);

  std::string bytes() const;
  int count() const;
  void unite(const CpuSet& other);
  bool operator==(const CpuSet& other) const;
  const cpu_set_t& native() const { return set_; }

 private:
  cpu_set_t set_{};
};

// While alive, the calling thread and every thread that enters `arena` run on `cpus`; each gets
// its own mask back when it leaves (the calling thread at the scope's end). TBB's worker threads
// keep the mask of the thread that made them, so those made while the build's ranks were bound
// to one core each would otherwise stay there. The scope's end waits (up to a few seconds) for
// the workers to leave the arena before it stops observing: oneTBB 2021 (Debian 12's) loses the
// observer's 40-byte proxy when a worker still inside the arena holds it at that moment
// (LeakSanitizer failed 5 tests of the sanitized suite in CI; tests/pipeline/cpu_set_test.cpp).
class CpuSetScope final : public tbb::task_scheduler_observer {
 public:
  CpuSetScope(tbb::task_arena& arena, const CpuSet& cpus);
  ~CpuSetScope() override;
  CpuSetScope(const CpuSetScope&) = delete;
  CpuSetScope& operator=(const CpuSetScope&) = delete;

  void on_scheduler_entry(bool worker) override;
  void on_scheduler_exit(bool worker) override;

 private:
  CpuSet cpus_;
  CpuSet caller_;  // the calling thread's mask before
  std::atomic<int> workers_inside_{0};
};

}  // namespace svx
