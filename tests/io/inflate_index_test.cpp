#include "io/inflate_index.h"

#include <gtest/gtest.h>

#include <random>
#include <thread>

#include "core/error.h"
#include "io_test_util.h"

namespace svx {
namespace {

using test::Bytes;

// Compressible but not trivial: runs of text-like bytes mixed with noise, so deflate emits many
// blocks with back-references reaching across checkpoints.
Bytes test_data(std::size_t size, uint32_t seed) {
  std::mt19937 rng(seed);
  Bytes out(size);
  for (std::size_t i = 0; i < size; ++i) {
    const auto r = static_cast<uint32_t>(rng());
    out[i] = (r & 0x300) ? std::byte(static_cast<unsigned char>('a' + (i / 7 + (i >> 12)) % 26))
                         : std::byte(static_cast<unsigned char>(r));
  }
  return out;
}

Bytes slice(const Bytes& data, std::size_t offset, std::size_t n) {
  return Bytes(data.begin() + static_cast<std::ptrdiff_t>(offset),
               data.begin() + static_cast<std::ptrdiff_t>(offset + n));
}

Bytes read(const InflateIndex& index, uint64_t offset, std::size_t n) {
  Bytes out(n);
  index.read(offset, out);
  return out;
}

class InflateIndexTest : public ::testing::TestWithParam<bool> {};  // gzip or zlib

TEST_P(InflateIndexTest, RandomAccessMatchesOriginal) {
  const bool gzip = GetParam();
  const Bytes data = test_data(3 << 20, 1);
  test::TempDir dir;
  const std::string path = dir.file(gzip ? "data.gz" : "data.z");
  test::write_file(path, test::compress(data, gzip));

  InflateIndexOptions options;
  options.min_spacing = 64 * 1024;  // many checkpoints on a small stream
  InflateIndex index(path, 0, InflateIndex::kToEndOfFile, options);
  EXPECT_EQ(index.is_gzip(), gzip);
  // Late first, then early, then in between: every read must come out right.
  for (uint64_t offset : {3000000ull, 10ull, 1500000ull, 0ull, 2999990ull, 777777ull}) {
    const std::size_t n = static_cast<std::size_t>(std::min<uint64_t>(5000, data.size() - offset));
    EXPECT_EQ(read(index, offset, n), slice(data, offset, n)) << "offset " << offset;
  }
  EXPECT_GT(index.checkpoint_count(), 10u);
  std::mt19937_64 rng(7);
  for (int i = 0; i < 200; ++i) {
    const uint64_t offset = rng() % data.size();
    const std::size_t n =
        static_cast<std::size_t>(std::min<uint64_t>(1 + rng() % 100000, data.size() - offset));
    ASSERT_EQ(read(index, offset, n), slice(data, offset, n)) << "offset " << offset;
  }
  EXPECT_EQ(index.scan_to_end(), data.size());
  EXPECT_EQ(index.uncompressed_size(), data.size());
}

INSTANTIATE_TEST_SUITE_P(GzipAndZlib, InflateIndexTest, ::testing::Bool());

TEST(InflateIndex, CompressedRangeInsideALargerFile) {
  const Bytes data = test_data(400000, 2);
  const Bytes prefix = test::to_bytes("some header text\n");
  const Bytes file = test::concat(test::concat(prefix, test::zlib(data)), test::to_bytes("tail"));
  test::TempDir dir;
  const std::string path = dir.file("embedded.bin");
  test::write_file(path, file);
  InflateIndex index(path, prefix.size(), file.size() - prefix.size() - 4);
  EXPECT_FALSE(index.is_gzip());
  EXPECT_EQ(read(index, 399000, 1000), slice(data, 399000, 1000));
  EXPECT_EQ(read(index, 0, 1000), slice(data, 0, 1000));
}

TEST(InflateIndex, ConcatenatedGzipMembersReadAsOneStream) {
  const Bytes a = test_data(300000, 3);
  const Bytes b = test_data(200001, 4);
  const Bytes c = test_data(100, 5);
  test::TempDir dir;
  const std::string path = dir.file("members.gz");
  test::write_file(path, test::concat(test::concat(test::gzip(a), test::gzip(b)), test::gzip(c)));
  const Bytes all = test::concat(test::concat(a, b), c);
  InflateIndexOptions options;
  options.min_spacing = 32 * 1024;
  InflateIndex index(path, 0, InflateIndex::kToEndOfFile, options);
  // Straddle both member boundaries, read back across them from checkpoints in later members.
  EXPECT_EQ(read(index, 299000, 2000), slice(all, 299000, 2000));
  EXPECT_EQ(read(index, 499000, 1101), slice(all, 499000, 1101));
  EXPECT_EQ(read(index, 350000, 150100), slice(all, 350000, 150100));
  EXPECT_EQ(read(index, 10, 10), slice(all, 10, 10));
  EXPECT_EQ(index.scan_to_end(), all.size());
  EXPECT_EQ(read(index, 0, all.size()), all);
}

TEST(InflateIndex, IndexStaysBoundedByThinning) {
  const Bytes data = test_data(2 << 20, 6);
  test::TempDir dir;
  const std::string path = dir.file("thin.gz");
  test::write_file(path, test::gzip(data));
  InflateIndexOptions options;
  options.min_spacing = 8 * 1024;
  options.max_checkpoints = 8;
  InflateIndex index(path, 0, InflateIndex::kToEndOfFile, options);
  EXPECT_EQ(index.scan_to_end(), data.size());
  EXPECT_LE(index.checkpoint_count(), 8u);
  EXPECT_GE(index.checkpoint_count(), 4u);
  EXPECT_GE(index.spacing(), 2u * 1024 * 1024 / 16);  // doubled until 8 checkpoints suffice
  for (uint64_t offset : {1900000ull, 5ull, 1000000ull, 250000ull}) {
    EXPECT_EQ(read(index, offset, 4096), slice(data, offset, 4096)) << offset;
  }
}

TEST(InflateIndex, ConcurrentReadsAreSafe) {
  const Bytes data = test_data(1 << 20, 8);
  test::TempDir dir;
  const std::string path = dir.file("mt.gz");
  test::write_file(path, test::gzip(data));
  InflateIndexOptions options;
  options.min_spacing = 32 * 1024;
  InflateIndex index(path, 0, InflateIndex::kToEndOfFile, options);
  std::atomic<int> failures{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      try {
        std::mt19937_64 rng(static_cast<uint64_t>(t));
        for (int i = 0; i < 50; ++i) {
          const uint64_t offset = rng() % (data.size() - 3000);
          if (read(index, offset, 3000) != slice(data, offset, 3000)) ++failures;
        }
      } catch (...) {
        ++failures;  // an exception escaping a thread would abort the whole test binary
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(failures.load(), 0);
}

TEST(InflateIndex, TruncatedDataNameTheFileAndOffset) {
  const Bytes data = test_data(500000, 9);
  Bytes compressed = test::gzip(data);
  compressed.resize(compressed.size() / 2);
  test::TempDir dir;
  const std::string path = dir.file("truncated.gz");
  test::write_file(path, compressed);
  InflateIndex index(path, 0, InflateIndex::kToEndOfFile);
  EXPECT_EQ(read(index, 0, 1000), slice(data, 0, 1000));  // the intact part still reads
  SVX_EXPECT_THROW_WITH(read(index, 400000, 1000), InputError, path,
                        "at byte " + std::to_string(compressed.size()), "truncated");
}

TEST(InflateIndex, CorruptDataNameTheFile) {
  const Bytes data = test_data(500000, 10);
  Bytes compressed = test::gzip(data);
  for (std::size_t i = compressed.size() / 3; i < compressed.size() / 3 + 64; ++i) {
    compressed[i] = std::byte{0xff};
  }
  test::TempDir dir;
  const std::string path = dir.file("corrupt.gz");
  test::write_file(path, compressed);
  InflateIndex index(path, 0, InflateIndex::kToEndOfFile);
  // Garbage can decode as valid deflate symbols; then only the check value at the end of the
  // stream (gzip CRC-32) catches it. Either way the error names the file and a byte offset.
  SVX_EXPECT_THROW_WITH(index.scan_to_end(), InputError, path, "at byte");
}

TEST(InflateIndex, RejectsDataThatIsNotCompressedAndReadsPastTheEnd) {
  test::TempDir dir;
  const std::string plain = dir.file("plain.bin");
  test::write_file(plain, std::string("this is not compressed"));
  SVX_EXPECT_THROW_WITH(InflateIndex(plain, 0, InflateIndex::kToEndOfFile), InputError, plain,
                        "expected gzip");
  SVX_EXPECT_THROW_WITH(InflateIndex(plain, 10, 100), InputError, plain, "past the end");

  const std::string small = dir.file("small.gz");
  test::write_file(small, test::gzip(test_data(1000, 11)));
  InflateIndex index(small, 0, InflateIndex::kToEndOfFile);
  SVX_EXPECT_THROW_WITH(read(index, 900, 200), InputError, small, "1000");
  // Once the size is known the check happens before decoding.
  SVX_EXPECT_THROW_WITH(read(index, 1000, 1), InputError, small, "past the end");
}

}  // namespace
}  // namespace svx
