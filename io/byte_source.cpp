#include "io/byte_source.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>

#include "core/durable_file.h"
#include "core/error.h"

namespace svx {

FileByteSource::FileByteSource(std::string path) : path_(std::move(path)) {
  fd_ = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw IoError(describe_errno(path_, "cannot open for reading", errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0) {
    const int err = errno;
    ::close(fd_);
    throw IoError(describe_errno(path_, "cannot stat", err));
  }
  if (S_ISDIR(st.st_mode)) {
    ::close(fd_);
    throw InputError(describe(path_, "is a directory, expected a volume file"));
  }
  size_ = static_cast<uint64_t>(st.st_size);
}

FileByteSource::~FileByteSource() {
  if (fd_ >= 0) ::close(fd_);
}

void FileByteSource::read_at(uint64_t offset, std::span<std::byte> dst) const {
  std::size_t done = 0;
  if (const int err = read_all_at(fd_, dst, offset, done)) {
    throw IoError(describe_errno(
        path_, fmt::format("read of {} bytes at byte {} failed", dst.size(), offset + done), err));
  }
  if (done < dst.size()) {
    throw InputError(describe_at(
        path_, offset + done,
        fmt::format("file ends here, expected {} more bytes of voxel data (file has {} bytes)",
                    dst.size() - done, offset + done)));
  }
}

}  // namespace svx
