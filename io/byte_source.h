#pragma once
// A read-only, random-access byte stream: a plain file read with pread, or the uncompressed
// bytes of a gzip/zlib range (io/inflate_index.h). The dense-array readers are written against
// this interface only, so every format gets the same box-reading code whether compressed or not.

#include <cstdint>
#include <span>
#include <string>

namespace svx {

class ByteSource {
 public:
  virtual ~ByteSource() = default;
  // Fills dst with the bytes at [offset, offset + dst.size()). Thread-safe. Throws InputError
  // when the data ends early (naming the file and the position), IoError when the OS fails.
  virtual void read_at(uint64_t offset, std::span<std::byte> dst) const = 0;
  // The file the bytes come from, for messages.
  virtual const std::string& path() const = 0;
  // An upper bound on the bytes the source can deliver (a file's size; for compressed data, what
  // its compressed bytes can at most expand to), to refuse headers that claim more.
  virtual uint64_t max_size() const { return ~uint64_t{0}; }
  // Checks whatever integrity data the source holds (compressed streams: their check values);
  // throws InputError naming the file when they do not match. A no-op for plain files.
  virtual void verify() const {}
};

// A file opened once and read with pread, which needs no lock: any number of threads may read
// at once.
class FileByteSource final : public ByteSource {
 public:
  explicit FileByteSource(std::string path);  // IoError when the file cannot be opened
  ~FileByteSource() override;
  FileByteSource(const FileByteSource&) = delete;
  FileByteSource& operator=(const FileByteSource&) = delete;

  void read_at(uint64_t offset, std::span<std::byte> dst) const override;
  const std::string& path() const override { return path_; }
  uint64_t size() const { return size_; }  // at open time
  uint64_t max_size() const override { return size_; }
  int fd() const { return fd_; }

 private:
  std::string path_;
  int fd_ = -1;
  uint64_t size_ = 0;
};

}  // namespace svx
