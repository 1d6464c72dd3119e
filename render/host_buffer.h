#pragma once
// The host-memory buffer policy of render/brick_pool.h. Storage is uninitialised (new T[n], not
// a vector): a large cache budget costs address space, not time, and pages are committed as
// bricks arrive; a slot is only read after its upload. Grows, never shrinks.

#include <algorithm>
#include <cstddef>
#include <memory>

namespace svx::render {

template <typename T>
class HostBuffer {
 public:
  void resize(std::size_t n, const char* /*what*/) {
    if (n > capacity_) {
      data_.reset(new T[n]);
      capacity_ = n;
    }
    size_ = n;
  }
  void upload(const T* src, std::size_t n, std::size_t offset, const char* /*what*/) {
    std::copy(src, src + n, data_.get() + offset);
  }
  T* data() const { return size_ > 0 ? data_.get() : nullptr; }
  std::size_t size() const { return size_; }

 private:
  std::unique_ptr<T[]> data_;
  std::size_t size_ = 0, capacity_ = 0;
};

}  // namespace svx::render
