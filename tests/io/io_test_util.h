#pragma once
// Helpers shared by the reader tests: a unique temporary directory, file writing, zlib/gzip
// compression of test data, reference box extraction and the crc32 the real-volume checksums
// use (zlib's crc32 equals Python's zlib.crc32).

#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <atomic>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/index3.h"
#include "core/voxel_type.h"
#include "io/volume_reader.h"
#include "tests/support/temp_dir.h"

namespace svx::test {

using Bytes = std::vector<std::byte>;

using svx::testing::TempDir;

inline void write_file(const std::string& path, const void* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) throw std::runtime_error("cannot write " + path);
}
inline void write_file(const std::string& path, const Bytes& data) {
  write_file(path, data.data(), data.size());
}
inline void write_file(const std::string& path, const std::string& text) {
  write_file(path, text.data(), text.size());
}

inline Bytes read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  Bytes out;
  char c;
  while (in.get(c)) out.push_back(static_cast<std::byte>(c));
  return out;
}

inline Bytes concat(const Bytes& a, const Bytes& b) {
  Bytes out = a;
  out.insert(out.end(), b.begin(), b.end());
  return out;
}
inline Bytes to_bytes(const std::string& s) {
  Bytes out(s.size());
  std::memcpy(out.data(), s.data(), s.size());
  return out;
}

// gzip (window_bits 31) or zlib (15) compression of data.
inline Bytes compress(const Bytes& data, bool gzip, int level = 6) {
  z_stream s{};
  if (deflateInit2(&s, level, Z_DEFLATED, gzip ? 31 : 15, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
    throw std::runtime_error("deflateInit2");
  }
  Bytes out(deflateBound(&s, static_cast<uLong>(data.size())));
  s.next_in = reinterpret_cast<Bytef*>(const_cast<std::byte*>(data.data()));
  s.avail_in = static_cast<uInt>(data.size());
  s.next_out = reinterpret_cast<Bytef*>(out.data());
  s.avail_out = static_cast<uInt>(out.size());
  if (deflate(&s, Z_FINISH) != Z_STREAM_END) throw std::runtime_error("deflate");
  out.resize(s.total_out);
  deflateEnd(&s);
  return out;
}
inline Bytes gzip(const Bytes& data) {
  return compress(data, true);
}
inline Bytes zlib(const Bytes& data) {
  return compress(data, false);
}

inline uint32_t crc32_of(const Bytes& data) {
  return static_cast<uint32_t>(
      ::crc32(0L, reinterpret_cast<const Bytef*>(data.data()), static_cast<uInt>(data.size())));
}
inline uint64_t sum_of(const Bytes& data) {
  uint64_t s = 0;
  for (std::byte b : data) s += std::to_integer<uint64_t>(b);
  return s;
}

// A volume of `dims` whose voxel values are a known function of position, as host-order bytes.
template <typename T>
Bytes make_volume(Index3 dims) {
  Bytes out(static_cast<std::size_t>(dims.product()) * sizeof(T));
  std::size_t i = 0;
  for (int64_t z = 0; z < dims.z; ++z) {
    for (int64_t y = 0; y < dims.y; ++y) {
      for (int64_t x = 0; x < dims.x; ++x, ++i) {
        T v;
        if constexpr (std::is_floating_point_v<T>) {
          v = static_cast<T>(x) * 0.5f - static_cast<T>(y) * 1.25f + static_cast<T>(z) * 100.0f;
        } else {
          v = static_cast<T>(x * 7 + y * 131 + z * 1031 - 300);
        }
        std::memcpy(out.data() + i * sizeof(T), &v, sizeof(T));
      }
    }
  }
  return out;
}

// Host-order bytes converted to `order` (for writing test files).
inline Bytes in_order(Bytes data, std::size_t element_size, ByteOrder order) {
  const bool host_little = std::endian::native == std::endian::little;
  if ((order == ByteOrder::kLittle) != host_little) {
    for (std::size_t i = 0; i + element_size <= data.size(); i += element_size) {
      for (std::size_t a = 0, b = element_size - 1; a < b; ++a, --b) {
        std::swap(data[i + a], data[i + b]);
      }
    }
  }
  return data;
}

// The bytes of `box` cut out of a whole volume by plain index arithmetic.
inline Bytes extract_box(const Bytes& volume, Index3 dims, std::size_t esize, const Box3& box) {
  Bytes out;
  for (int64_t z = box.lo.z; z < box.hi.z; ++z) {
    for (int64_t y = box.lo.y; y < box.hi.y; ++y) {
      const std::size_t start =
          static_cast<std::size_t>(((z * dims.y + y) * dims.x + box.lo.x)) * esize;
      const std::size_t n = static_cast<std::size_t>(box.hi.x - box.lo.x) * esize;
      out.insert(out.end(), volume.begin() + static_cast<std::ptrdiff_t>(start),
                 volume.begin() + static_cast<std::ptrdiff_t>(start + n));
    }
  }
  return out;
}

inline Bytes read_box(const VolumeReader& reader, const Box3& box) {
  Bytes out(static_cast<std::size_t>(box.volume()) * voxel_type_size(reader.info().type));
  reader.read_box(box, out);
  return out;
}

// Boxes of every shape the readers treat differently: whole volume, whole z-planes, full-width
// rows, partial rows, single voxels at the corners, a box touching the far corner.
inline std::vector<Box3> probe_boxes(Index3 d) {
  return {
      {{0, 0, 0}, d},
      {{0, 0, d.z / 2}, {d.x, d.y, d.z / 2 + 1}},
      {{0, d.y / 3, 1}, {d.x, d.y - 1, d.z}},
      {{d.x / 4, d.y / 4, d.z / 4}, {d.x / 2 + 1, d.y / 2 + 1, d.z / 2 + 1}},
      {{0, 0, 0}, {1, 1, 1}},
      {{d.x - 1, d.y - 1, d.z - 1}, d},
      {{d.x / 2, d.y / 2, d.z / 2}, d},
  };
}

// Every probe box read through reader equals the same box cut from `expected`.
inline void expect_reads_match(const VolumeReader& reader, const Bytes& expected) {
  const VolumeInfo& info = reader.info();
  const std::size_t esize = voxel_type_size(info.type);
  for (const Box3& box : probe_boxes(info.dims)) {
    SCOPED_TRACE(::testing::Message()
                 << "box lo=(" << box.lo.x << "," << box.lo.y << "," << box.lo.z << ") hi=("
                 << box.hi.x << "," << box.hi.y << "," << box.hi.z << ")");
    EXPECT_EQ(read_box(reader, box), extract_box(expected, info.dims, esize, box));
  }
}

// Appends little- or big-endian binary values (for NIfTI headers).
class ByteWriter {
 public:
  ByteWriter(std::size_t size, ByteOrder order) : data_(size), order_(order) {}
  template <typename T>
  void put(std::size_t offset, T value) {
    Bytes raw(sizeof(T));
    std::memcpy(raw.data(), &value, sizeof(T));
    raw = in_order(raw, sizeof(T), order_);
    std::memcpy(data_.data() + offset, raw.data(), sizeof(T));
  }
  void put_text(std::size_t offset, const char* text, std::size_t n) {
    std::memcpy(data_.data() + offset, text, n);
  }
  const Bytes& bytes() const { return data_; }

 private:
  Bytes data_;
  ByteOrder order_;
};

// EXPECT that `statement` throws `Exception` whose message contains every `needles` string.
#define SVX_EXPECT_THROW_WITH(statement, Exception, ...)                        \
  do {                                                                          \
    try {                                                                       \
      statement;                                                                \
      ADD_FAILURE() << "expected " #Exception " from " #statement;              \
    } catch (const Exception& e) {                                              \
      for (const std::string& needle : std::vector<std::string>{__VA_ARGS__}) { \
        EXPECT_NE(std::string(e.what()).find(needle), std::string::npos)        \
            << "message '" << e.what() << "' lacks '" << needle << "'";         \
      }                                                                         \
    }                                                                           \
  } while (0)

}  // namespace svx::test
