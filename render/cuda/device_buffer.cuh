#pragma once
// The device-memory buffer policy of render/brick_pool.h (and the CUDA backend's per-frame
// arrays): cudaMalloc'ed, grows and never shrinks, uploads through the calling thread's pinned
// staging buffer (render/cuda/staged_upload.cuh: asynchronous, complete before the next launch
// on the default stream). Errors throw DeviceError naming what was being allocated or copied.

#include <cuda_runtime.h>

#include <cstddef>
#include <string>

#include "render/cuda/staged_upload.cuh"
#include "render/render_backend.h"

namespace svx::render::cuda {

inline void check(cudaError_t err, const char* what) {
  if (err != cudaSuccess)
    throw DeviceError(std::string("CUDA: ") + what + ": " + cudaGetErrorString(err));
}

template <typename T>
class DeviceBuffer {
 public:
  DeviceBuffer() = default;
  ~DeviceBuffer() { release(); }
  DeviceBuffer(const DeviceBuffer&) = delete;
  DeviceBuffer& operator=(const DeviceBuffer&) = delete;

  void resize(std::size_t n, const char* what) {
    if (n <= capacity_) {
      size_ = n;
      return;
    }
    release();
    if (n > 0) check(cudaMalloc(&ptr_, n * sizeof(T)), what);
    capacity_ = size_ = n;
  }
  void upload(const T* src, std::size_t n, std::size_t offset, const char* what) {
    staged_upload(ptr_ + offset, src, n * sizeof(T), what);
  }
  T* data() const { return size_ > 0 ? ptr_ : nullptr; }
  std::size_t size() const { return size_; }

 private:
  void release() {
    if (ptr_ != nullptr) cudaFree(ptr_);
    ptr_ = nullptr;
    capacity_ = size_ = 0;
  }
  T* ptr_ = nullptr;
  std::size_t size_ = 0, capacity_ = 0;
};

}  // namespace svx::render::cuda
