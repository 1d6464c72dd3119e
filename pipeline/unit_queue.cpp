#include "pipeline/unit_queue.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>

#include "core/durable_file.h"
#include "core/error.h"

namespace svx {

std::filesystem::path UnitQueue::folder(const std::filesystem::path& work_root) {
  return work_root / "queue";
}

UnitQueue::UnitQueue(const std::filesystem::path& work_root, int depth)
    : path_(folder(work_root) / fmt::format("d{}", depth)) {
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw IoError(describe_errno(path_.string(), "cannot open the unit queue", errno));
}

UnitQueue::~UnitQueue() {
  if (fd_ >= 0) ::close(fd_);
}

uint64_t UnitQueue::claim() {
  // Separate open() calls have separate locks, so threads of one process exclude each other too.
  while (::flock(fd_, LOCK_EX) != 0) {
    if (errno != EINTR)
      throw IoError(describe_errno(path_.string(), "cannot lock the unit queue", errno));
  }
  struct Unlock {
    int fd;
    ~Unlock() { ::flock(fd, LOCK_UN); }
  } unlock{fd_};
  unsigned char bytes[8] = {};
  std::size_t got = 0;
  if (const int err = read_all_at(fd_, bytes, 0, got))
    throw IoError(describe_errno(path_.string(), "cannot read the unit queue", err));
  uint64_t next = 0;
  if (got == sizeof bytes) {
    for (int i = 0; i < 8; ++i) next |= uint64_t(bytes[i]) << (8 * i);
  } else if (got != 0) {
    throw FormatError(describe(path_.string(), "damaged unit queue (expected 8 bytes)"));
  }
  for (int i = 0; i < 8; ++i) bytes[i] = (unsigned char)((next + 1) >> (8 * i));
  if (const int err = write_all_at(fd_, bytes, 0))
    throw IoError(describe_errno(path_.string(), "cannot advance the unit queue", err));
  return next;
}

}  // namespace svx
