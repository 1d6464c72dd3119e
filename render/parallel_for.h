#pragma once
// The CPU launch wrapper (pbrt's ParallelFor): parallel_for("name", n, f) runs f(i) for
// i ∈ [0, n) on the TBB pool in blocks of work items (tile order, render/frame_view.h), and
// records the wall time under the kernel's name. render/cuda/cuda_parallel_for.cuh is the same
// call on the GPU: one kernel launch, timed with CUDA events.

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cstdint>

#include "render/kernel_timer.h"

namespace svx::render {

template <typename F>
void parallel_for(const char* name, uint64_t n, F&& f, KernelTimer* timer = nullptr) {
  const auto start = std::chrono::steady_clock::now();
  // 64 items = one 8×8 tile per task: enough work to amortise scheduling, small enough to
  // balance rays of very different cost.
  tbb::parallel_for(tbb::blocked_range<uint64_t>(0, n, 64),
                    [&](const tbb::blocked_range<uint64_t>& r) {
                      for (uint64_t i = r.begin(); i != r.end(); ++i) f(i);
                    });
  if (timer != nullptr)
    timer->record(name,
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

}  // namespace svx::render
