#pragma once
// The GPU side of the launch wrapper, with the CPU one's signature (render/parallel_for.h):
// parallel_for("name", n, f, timer) is one kernel launch of ⌈n / 128⌉ blocks running f(i) for
// i ∈ [0, n), timed with CUDA events and recorded under its name; a failed launch throws
// DeviceError naming the kernel. f is a __device__ lambda (nvcc --extended-lambda).
//
// It waits for the kernel to finish: every launch's time is reported per frame, and what
// follows a launch (the image download, the display buffer's unmap) waits for it anyway.

#include <cuda_runtime.h>

#include <cstdint>
#include <string>

#include "render/cuda/device_buffer.cuh"
#include "render/kernel_timer.h"

namespace svx::render::cuda {

// SVX_CUDA_MIN_BLOCKS (the CMake option of that name, 6 by default; 0: no bound): at least that
// many blocks of 128 threads resident per multiprocessor, which caps the registers a thread may
// use at 65 536 / (128 · blocks). Without a bound the split ray kernel took 140 registers a
// thread: 3 blocks, 18.75 % occupancy, latency-bound. Capped at 6 blocks (≤ 85 registers) the
// steady 4K kernel on an H100 took 8.1–8.6 ms instead of 10.8, images byte-identical (4 blocks:
// 9.4–9.5 ms; docs/RENDERING.md, "Register cap").
#ifndef SVX_CUDA_MIN_BLOCKS
#define SVX_CUDA_MIN_BLOCKS 0
#endif

template <typename F>
#if SVX_CUDA_MIN_BLOCKS > 0
__global__ void __launch_bounds__(128, SVX_CUDA_MIN_BLOCKS) for_each_item(uint64_t n, F f) {
#else
__global__ void for_each_item(uint64_t n, F f) {
#endif
  const uint64_t i = uint64_t(blockIdx.x) * blockDim.x + threadIdx.x;
  if (i < n) f(i);
}

template <typename F>
void parallel_for(const char* name, uint64_t n, F f, KernelTimer* timer = nullptr) {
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
  if (err == cudaSuccess) cudaEventElapsedTime(&ms, start, stop);
  cudaEventDestroy(start);
  cudaEventDestroy(stop);
  check(err, (std::string(name) + " kernel").c_str());
  if (timer != nullptr) timer->record(name, double(ms) * 1e-3);
}

}  // namespace svx::render::cuda
