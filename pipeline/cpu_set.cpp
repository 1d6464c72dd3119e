#include "pipeline/cpu_set.h"

#include <chrono>
#include <cstring>
#include <optional>
#include <thread>

#include "core/error.h"

namespace svx {
namespace {

// The mask a worker had when it entered the scope's arena, restored when it leaves.
thread_local std::optional<CpuSet> mask_before_entry;

void set_this_thread(const CpuSet& cpus) {
  // A mask the kernel refuses (CPUs taken away meanwhile) leaves the thread where it was: the
  // phase then runs on fewer CPUs, never fails for it.
  (void)sched_setaffinity(0, sizeof(cpu_set_t), &cpus.native());
}

}  // namespace

CpuSet CpuSet::of_this_thread() {
  CpuSet s;
  if (sched_getaffinity(0, sizeof(cpu_set_t), &s.set_) != 0) CPU_ZERO(&s.set_);
  return s;
}

CpuSet CpuSet::from_bytes(const std::string& bytes) {
  if (bytes.size() != sizeof(cpu_set_t)) {
    throw FormatError("a CPU mask of " + std::to_string(bytes.size()) + " bytes, expected " +
                      std::to_string(sizeof(cpu_set_t)));
  }
  CpuSet s;
  std::memcpy(&s.set_, bytes.data(), sizeof(cpu_set_t));
  return s;
}

std::string CpuSet::bytes() const {
  return std::string(reinterpret_cast<const char*>(&set_), sizeof(cpu_set_t));
}

int CpuSet::count() const {
  return CPU_COUNT(&set_);
}

void CpuSet::unite(const CpuSet& other) {
  CPU_OR(&set_, &set_, &other.set_);
}

bool CpuSet::operator==(const CpuSet& other) const {
  return CPU_EQUAL(&set_, &other.set_) != 0;
}

CpuSetScope::CpuSetScope(tbb::task_arena& arena, const CpuSet& cpus)
    : tbb::task_scheduler_observer(arena), cpus_(cpus), caller_(CpuSet::of_this_thread()) {
  set_this_thread(cpus_);
  observe(true);
}

CpuSetScope::~CpuSetScope() {
  // Workers linger in an arena for a moment after its work; stop observing once they are out
  // (cpu_set.h). A worker that stays longer only costs the proxy, never the build.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (workers_inside_.load(std::memory_order_acquire) > 0 &&
         std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  observe(false);  // waits for the callbacks in progress
  set_this_thread(caller_);
}

void CpuSetScope::on_scheduler_entry(bool worker) {
  if (!worker) return;  // the caller was moved by the constructor
  workers_inside_.fetch_add(1, std::memory_order_acq_rel);
  mask_before_entry = CpuSet::of_this_thread();
  set_this_thread(cpus_);
}

void CpuSetScope::on_scheduler_exit(bool worker) {
  if (!worker) return;
  if (mask_before_entry) {
    set_this_thread(*mask_before_entry);
    mask_before_entry.reset();
  }
  workers_inside_.fetch_sub(1, std::memory_order_acq_rel);
}

}  // namespace svx
