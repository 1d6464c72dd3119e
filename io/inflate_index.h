#pragma once
// Random access into gzip- or zlib-compressed data, so a compressed volume can be read box by
// box like a raw file.
//
// Strategy (zlib's examples/zran.c): deflate data can only be decoded front to back, but the
// decoder's whole state at a deflate block boundary is small: the bit position in the
// compressed stream plus the last 32 KiB of output (the window back-references may reach).
// InflateIndex decompresses sequentially and, every `spacing` uncompressed bytes, records such a
// checkpoint at the next block boundary. A read at offset X resumes from whichever is closest
// before X: the live decoder (if it has not yet passed X) or the last checkpoint before X,
// restored with inflatePrime (the partial byte) + inflateSetDictionary (the window) on a raw
// inflate. Consequences:
//   * reading z-slabs in order is one sequential pass over the data, no matter how many reads;
//   * a read behind the decoder costs at most `spacing` bytes of redundant decompression once
//     the region has been indexed (and one pass up to it otherwise);
//   * memory is bounded: spacing starts at max(min_spacing, size_hint / max_checkpoints), and
//     whenever the index would exceed max_checkpoints it drops every other checkpoint and doubles
//     the spacing, so the windows never exceed max_checkpoints x 32 KiB (32 MiB by default) even
//     when the uncompressed size is not known in advance.
// The format is detected from the first bytes (zlib's windowBits 15+32 auto-detection);
// concatenated gzip members (pigz, cat a.gz b.gz) are read as one stream. Trailing bytes after
// the last member that do not start a new gzip member are ignored, as gzip does.
// Corruption is detected where it breaks the deflate structure, or by the member's check value
// (CRC-32 and ISIZE / Adler-32) when decoding from the start of a member reaches its end; bytes
// decoded from a checkpoint, or before the end is reached, cannot be verified (the check covers
// whole members), so a random read of damaged data may return garbage without an error. verify()
// closes that gap: one pass from byte 0 to the end of the last member, every check value compared
// and a missing trailer (a truncated file) refused; a reader calls it once (svx-build does, per
// build) and every later read is of verified data.
//
// Thread-safe: one mutex serialises reads (there is one decoder); callers that need parallel
// decompression open several InflateIndex objects.

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "io/byte_source.h"

namespace svx {

struct InflateIndexOptions {
  uint64_t size_hint = 0;              // expected uncompressed size, 0 when unknown
  uint64_t min_spacing = 1ull << 20;   // never checkpoint more often than this
  std::size_t max_checkpoints = 1024;  // bound on the index (each holds up to 32 KiB)
};

class InflateIndex final : public ByteSource {
 public:
  static constexpr uint64_t kToEndOfFile = ~uint64_t{0};

  // The compressed data are bytes [offset, offset + length) of the file at path (length
  // kToEndOfFile: up to the end of the file). Throws
  // InputError when the range lies outside the file or does not start like gzip/zlib data,
  // IoError when the file cannot be read.
  InflateIndex(std::string path, uint64_t offset, uint64_t length,
               InflateIndexOptions options = {});
  ~InflateIndex() override;
  InflateIndex(const InflateIndex&) = delete;
  InflateIndex& operator=(const InflateIndex&) = delete;

  // Fills dst with uncompressed bytes [uncompressed_offset, + dst.size()). Throws InputError
  // naming the file and the compressed byte offset when the data are corrupt or end early.
  void read(uint64_t uncompressed_offset, std::span<std::byte> dst) const;
  void read_at(uint64_t offset, std::span<std::byte> dst) const override { read(offset, dst); }
  const std::string& path() const override;
  // The uncompressed size once known, else the most the compressed bytes can expand to.
  uint64_t max_size() const override;
  // Decodes from byte 0 to the end (once: later calls return at once), comparing every member's
  // check value; throws InputError naming the file and the compressed byte offset on a mismatch,
  // corrupt data or a stream that ends before its trailer. Indexes the data on the way.
  void verify() const override;

  bool is_gzip() const;  // false: zlib
  // The uncompressed size, once a read has reached the end of the stream.
  std::optional<uint64_t> uncompressed_size() const;
  // Decompresses (and indexes) everything not yet seen; returns the uncompressed size.
  uint64_t scan_to_end() const;
  std::size_t checkpoint_count() const;
  uint64_t spacing() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace svx
