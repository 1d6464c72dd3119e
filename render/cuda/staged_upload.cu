#include <cuda_runtime.h>

#include <cstring>
#include <mutex>
#include <vector>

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

// The stages, lent to one copy at a time. Never destroyed, nor are the stages: a destructor at
// exit would call the CUDA runtime after its own teardown (svx-render crashed there on the H200
// when each thread's stage had one); the process's exit releases the pinned memory.
class StagePool {
 public:
  static StagePool& instance() {
    static StagePool* pool = new StagePool;
    return *pool;
  }
  void reserve(std::size_t stages) {
    for (;;) {
      {
        std::lock_guard lock(mutex_);
        if (created_ >= stages) return;
        ++created_;
      }
      ThreadStage* s = new ThreadStage;
      std::lock_guard lock(mutex_);
      free_.push_back(s);
    }
  }
  ThreadStage* acquire() {
    {
      std::lock_guard lock(mutex_);
      if (!free_.empty()) {
        ThreadStage* s = free_.back();
        free_.pop_back();
        return s;
      }
      ++created_;
    }
    return new ThreadStage;  // more copies at once than reserved
  }
  void release(ThreadStage* s) {
    std::lock_guard lock(mutex_);
    free_.push_back(s);
  }

 private:
  std::mutex mutex_;
  std::vector<ThreadStage*> free_;
  std::size_t created_ = 0;
};

}  // namespace

void reserve_staged_uploads(std::size_t concurrent) {
  StagePool::instance().reserve(concurrent);
}

void staged_upload(void* device_dst, const void* host_src, std::size_t bytes, const char* what) {
  if (bytes == 0) return;
  if (bytes > ThreadStage::kHalf) {
    check(cudaMemcpy(device_dst, host_src, bytes, cudaMemcpyHostToDevice), what);
    return;
  }
  StagePool& pool = StagePool::instance();
  ThreadStage* stage = pool.acquire();
  try {
    stage->copy(device_dst, host_src, bytes, what);
  } catch (...) {
    pool.release(stage);
    throw;
  }
  pool.release(stage);
}

}  // namespace svx::render::cuda
