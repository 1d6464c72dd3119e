#include <cuda_runtime.h>

#include <cstring>

#include "render/cuda/device_buffer.cuh"
#include "render/cuda/staged_upload.cuh"

namespace svx::render::cuda {
namespace {

class ThreadStage {
 public:
  static constexpr std::size_t kHalf = std::size_t(2) << 20;

  ThreadStage() {
    check(cudaHostAlloc(reinterpret_cast<void**>(&pinned_), 2 * kHalf, cudaHostAllocDefault),
          "pinned staging buffer");
    check(cudaStreamCreate(&stream_), "upload stream");
    for (cudaEvent_t& e : sent_)
      check(cudaEventCreateWithFlags(&e, cudaEventDisableTiming), "upload event");
  }
  ThreadStage(const ThreadStage&) = delete;
  ThreadStage& operator=(const ThreadStage&) = delete;

  void copy(void* dst, const void* src, std::size_t bytes, const char* what) {
    if (used_ + bytes > kHalf) {  // this half is full: mark its copies, take the other
      check(cudaEventRecord(sent_[half_], stream_), what);
      half_ ^= 1;
      check(cudaEventSynchronize(sent_[half_]), what);  // its copies have left it
      used_ = 0;
    }
    char* stage = pinned_ + std::size_t(half_) * kHalf + used_;
    std::memcpy(stage, src, bytes);
    check(cudaMemcpyAsync(dst, stage, bytes, cudaMemcpyHostToDevice, stream_), what);
    used_ += (bytes + 255) & ~std::size_t(255);
  }

 private:
  char* pinned_ = nullptr;
  cudaStream_t stream_ = nullptr;
  cudaEvent_t sent_[2] = {};
  int half_ = 0;
  std::size_t used_ = 0;
};

}  // namespace

void staged_upload(void* device_dst, const void* host_src, std::size_t bytes, const char* what) {
  if (bytes == 0) return;
  if (bytes > ThreadStage::kHalf) {
    check(cudaMemcpy(device_dst, host_src, bytes, cudaMemcpyHostToDevice), what);
    return;
  }
  // Never destroyed: a destructor at thread exit would call the CUDA runtime after its own
  // teardown at process exit (svx-render crashed there on the H200); the process's exit
  // releases the pinned memory. One per thread that uploads (the renderer's and TBB's).
  thread_local ThreadStage* stage = new ThreadStage;
  stage->copy(device_dst, host_src, bytes, what);
}

}  // namespace svx::render::cuda
