#pragma once
// The GPU side of the launch wrapper (render/parallel_for.h): parallel_for("name", n, f) is one
// kernel launch of ⌈n / 128⌉ blocks running f(i) for i ∈ [0, n), timed with CUDA events and
// recorded under its name. f is a __device__ lambda (nvcc --extended-lambda).

#include <cuda_runtime.h>

#include <cstdint>

#include "render/kernel_timer.h"

namespace svx::render::cuda {

template <typename F>
__global__ void for_each_item(uint64_t n, F f) {
  const uint64_t i = uint64_t(blockIdx.x) * blockDim.x + threadIdx.x;
  if (i < n) f(i);
}

// Returns the launch's error (cudaSuccess when the kernel ran).
template <typename F>
cudaError_t parallel_for(const char* name, uint64_t n, F f, KernelTimer* timer) {
  constexpr unsigned kBlock = 128;  // 2 tiles of 8×8 pixels per block: coherent warps
  cudaEvent_t start, stop;
  cudaEventCreate(&start);
  cudaEventCreate(&stop);
  cudaEventRecord(start);
  const unsigned blocks = unsigned((n + kBlock - 1) / kBlock);
  if (blocks > 0) for_each_item<<<blocks, kBlock>>>(n, f);
  cudaEventRecord(stop);
  cudaError_t err = cudaGetLastError();
  if (err == cudaSuccess) err = cudaEventSynchronize(stop);
  float ms = 0.0f;
  cudaEventElapsedTime(&ms, start, stop);
  cudaEventDestroy(start);
  cudaEventDestroy(stop);
  if (timer != nullptr && err == cudaSuccess) timer->record(name, double(ms) * 1e-3);
  return err;
}

}  // namespace svx::render::cuda
