#pragma once
// Files that appear complete or not at all: written under "<path>.tmp", fsynced, renamed over
// <path>, and the directory fsynced. A crash at any instant leaves either the old file (or none)
// or the new one, never a torn file under the final name.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

namespace svx {

// Throws IoError naming the file (ENOSPC, EIO, …); the temporary file is removed on failure.
void write_file_atomically(const std::filesystem::path& path, std::span<const uint8_t> bytes);
// Reads a whole file; IoError when it cannot.
std::vector<uint8_t> read_whole_file(const std::filesystem::path& path);
// fsync of a directory, so a rename inside it is durable.
void sync_directory(const std::filesystem::path& directory);
// fsync of a file by name (its data and metadata).
void sync_file(const std::filesystem::path& path);
// Writes all of `bytes` at `offset` of an open file, looping over short writes and EINTR.
// Returns 0, or the errno of the failure (EIO for a write that makes no progress).
int write_all_at(int fd, std::span<const uint8_t> bytes, uint64_t offset);
// Reads up to out.size() bytes at `offset`, looping over short reads and EINTR; `done` says how
// many were read (fewer only at the end of the file). Returns 0, or the errno of the failure.
int read_all_at(int fd, std::span<uint8_t> out, uint64_t offset, std::size_t& done);
inline int read_all_at(int fd, std::span<std::byte> out, uint64_t offset, std::size_t& done) {
  return read_all_at(fd, {reinterpret_cast<uint8_t*>(out.data()), out.size()}, offset, done);
}

}  // namespace svx
