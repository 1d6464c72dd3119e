#pragma once
// Shared by the libFuzzer targets: the fuzzed bytes written to a scratch file (the readers open
// files by name), and the one rule every target checks: bad input may only ever end in an
// svx::Error (a clean message). A crash, a sanitizer report, a hang past libFuzzer's -timeout,
// or any other exception (bad_alloc, invalid_argument, ...) is a finding.

#include <fcntl.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "io/volume_reader.h"

namespace svx::fuzz {

// A directory of this process's scratch files (in $TMPDIR, ideally a tmpfs).
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::filesystem::path d =
        std::filesystem::path(tmp ? tmp : "/tmp") / ("svx-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::string write_scratch(const std::string& name, const uint8_t* data, std::size_t size) {
  const std::string path = (scratch_dir() / name).string();
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) std::abort();
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd, data + done, size - done);
    if (n <= 0) std::abort();
    done += static_cast<std::size_t>(n);
  }
  ::close(fd);
  return path;
}

// Runs f; svx::Error is the expected outcome of bad input, anything else aborts (a finding).
template <class F>
void expect_clean(F&& f) {
  try {
    f();
  } catch (const Error&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz finding: not an svx::Error: %s\n", e.what());
    std::abort();
  }
}

// What a build does with a reader: boxes (the whole volume when small), then verify().
inline void exercise(const VolumeReader& reader) {
  const VolumeInfo& info = reader.info();
  const Index3 d = info.dims;
  const uint64_t esize = voxel_type_size(info.type);
  auto read = [&](const Box3& box) {
    std::vector<std::byte> dst(static_cast<std::size_t>(box.volume()) * esize);
    reader.read_box(box, dst);
  };
  if (static_cast<uint64_t>(d.product()) * esize <= (16u << 20)) {
    read({{0, 0, 0}, d});
  } else {
    read({{0, 0, 0}, {std::min<int64_t>(d.x, 8), std::min<int64_t>(d.y, 8), 1}});
    read({{d.x - 1, d.y - 1, d.z - 1}, d});
  }
  read({{d.x / 2, 0, d.z / 2}, {d.x, std::min<int64_t>(d.y, 2), d.z / 2 + 1}});
  reader.verify();
}

// Opens `path` as a volume and exercises it, under expect_clean.
inline void fuzz_volume_file(const std::string& spec, const VolumeOpenOptions& options = {}) {
  expect_clean([&] {
    const auto reader = open_volume(spec, options);
    exercise(*reader);
  });
}

// The fuzzer's bytes cut at each occurrence of `separator` (multi-file inputs: a Zarr array's
// metadata and chunk, a DICOM series' slices).
inline std::vector<std::string_view> split_input(const uint8_t* data, std::size_t size,
                                                 std::string_view separator) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  std::vector<std::string_view> parts;
  std::size_t at = 0;
  for (std::size_t next; (next = all.find(separator, at)) != std::string_view::npos;
       at = next + separator.size())
    parts.push_back(all.substr(at, next - at));
  parts.push_back(all.substr(at));
  return parts;
}

// A fresh scratch sub-directory `name` (its old files removed).
inline std::filesystem::path fresh_scratch_dir(const std::string& name) {
  const std::filesystem::path d = scratch_dir() / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace svx::fuzz
