#pragma once
// Builds and checks the 24-byte record header every database value starts with
// (docs/FORMAT.md §3), and wraps the two primitives it relies on: CRC-32 (zlib polynomial) and
// LZO1X-1. The checks throw FormatError with the problem only; callers add file and key.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "db/database_format.h"

namespace svx::dbformat {

struct RecordHeader {
  Magic magic{};
  uint16_t major = 0;
  uint16_t minor = 0;
  Codec codec = Codec::kNone;
  uint16_t reserved = 0;
  uint32_t raw_size = 0;
  uint32_t stored_size = 0;
  uint32_t crc = 0;
};

// zlib crc32 of `bytes`, continuing from `crc` (0 to start).
uint32_t crc32_of(std::span<const uint8_t> bytes, uint32_t crc = 0);
// The checksum a record header carries: over its first 20 bytes, then the stored payload.
uint32_t record_crc(std::span<const uint8_t> header_first20, std::span<const uint8_t> stored);

// LZO1X-1. The output may be larger than the input for incompressible data; encode_record
// then stores the payload raw (codec 0).
std::vector<uint8_t> lzo_compress(std::span<const uint8_t> raw);
// Throws FormatError unless `stored` decompresses to exactly raw_size bytes.
std::vector<uint8_t> lzo_decompress(std::span<const uint8_t> stored, std::size_t raw_size);

enum class Compression { kNever, kIfSmaller };

// A complete record value: header (current format version) + payload, LZO-compressed when
// allowed and smaller, checksummed.
std::vector<uint8_t> encode_record(const Magic& magic, std::span<const uint8_t> payload,
                                   Compression compression);

// Parses the 24 header bytes without checking anything beyond the length.
RecordHeader parse_record_header(std::span<const uint8_t> record);

// Checks length, magic, major version, stored size, CRC and codec, in that order, and returns
// the raw payload. Each failure is a FormatError with its own message.
// Every check decode_record makes short of decompressing (magic, version, sizes, CRC, codec).
RecordHeader check_record(std::span<const uint8_t> record, const Magic& expected);
std::vector<uint8_t> decode_record(std::span<const uint8_t> record, const Magic& expected);

// Recomputes the CRC of a record in place (tests use it to forge records that pass the CRC
// but fail a later check).
void reseal_record(std::span<uint8_t> record);

}  // namespace svx::dbformat
