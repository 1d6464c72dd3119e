#pragma once
// The byte layout of an octree database, as constants (docs/FORMAT.md is the prose version;
// tests/db/database_format_test.cpp checks the two agree). Everything a reader or writer needs
// to know about tags, magics, sizes and offsets lives here, so no other file holds a bare
// offset or version number.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "core/node_key.h"

namespace svx::dbformat {

// ---- Versions ---------------------------------------------------------------------------
// OpenVDB-style named versions: code that depends on the version switches on these names,
// never on bare numbers. A new minor version only appends (fields, record kinds); a new major
// version may change anything and old readers refuse it.
enum FormatVersion : uint32_t {
  kFormatV1_0 = (1u << 16) | 0u,
  kFormatV1_1 = (1u << 16) | 1u,  // header payload: inner_overlap appended (96 bytes)
  // i16 labels stored as their own values (two's complement, value_offset 0) instead of
  // offset by 32768; metadata `labels` (the label values present and their voxel counts).
  kFormatV1_2 = (1u << 16) | 2u,
  kFormatCurrent = kFormatV1_2,
};
constexpr uint16_t format_major(FormatVersion v) {
  return uint16_t(uint32_t(v) >> 16);
}
constexpr uint16_t format_minor(FormatVersion v) {
  return uint16_t(uint32_t(v) & 0xFFFFu);
}

// True for the major versions this build can read.
constexpr bool is_known_major(uint16_t major) {
  switch (major) {
    case format_major(kFormatV1_0):
      return true;
    default:
      return false;
  }
}

// ---- Byte helpers -------------------------------------------------------------------------
// Explicit byte-by-byte encoding: the on-disk layout never depends on the host's endianness
// or on struct padding.
inline void put_le16(uint8_t* p, uint16_t v) {
  p[0] = uint8_t(v);
  p[1] = uint8_t(v >> 8);
}
inline void put_le32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = uint8_t(v >> (8 * i));
}
inline void put_le64(uint8_t* p, uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = uint8_t(v >> (8 * i));
}
inline void put_be32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = uint8_t(v >> (8 * (3 - i)));
}
inline uint16_t get_le16(const uint8_t* p) {
  return uint16_t(p[0] | (p[1] << 8));
}
inline uint32_t get_le32(const uint8_t* p) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
inline uint64_t get_le64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
inline uint32_t get_be32(const uint8_t* p) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v = (v << 8) | p[i];
  return v;
}

// ---- Keys ---------------------------------------------------------------------------------
// Tags order the btree: 'B' bricks < 'H' header < 'M' metadata < 'N' node summaries; inside
// 'B' and 'N' the big-endian fields order records by depth, z, y, x (NodeKey's order).
inline constexpr uint8_t kBrickTag = 'B';
inline constexpr uint8_t kNodeTag = 'N';
inline constexpr uint8_t kHeaderTag = 'H';
inline constexpr uint8_t kMetadataTag = 'M';

// tag u8, depth u8, z u32 BE, y u32 BE, x u32 BE
inline constexpr std::size_t kNodeKeySize = 14;
inline constexpr std::size_t kKeyDepthOffset = 1;
inline constexpr std::size_t kKeyZOffset = 2;
inline constexpr std::size_t kKeyYOffset = 6;
inline constexpr std::size_t kKeyXOffset = 10;
static_assert(kKeyXOffset + 4 == kNodeKeySize);

inline constexpr std::string_view kHeaderKey = "Hheader";      // 7 bytes
inline constexpr std::string_view kMetadataKey = "Mmetadata";  // 9 bytes
static_assert(kHeaderKey.size() == 7 && kMetadataKey.size() == 9);

// Depth fits the key's u8; coordinates at depth d lie in [0, 2^d), so d ≤ 32 keeps them in u32.
inline constexpr uint32_t kMaxDepthCount = 32;

// True for keys a database of `depth_count` levels can hold: depth < depth_count and
// x, y, z < 2^depth. Only such keys are encoded (a larger depth would not fit the u8).
constexpr bool in_octree(const NodeKey& key, uint32_t depth_count) {
  return key.depth < depth_count && key.depth < 64 && (uint64_t(key.x) >> key.depth) == 0 &&
         (uint64_t(key.y) >> key.depth) == 0 && (uint64_t(key.z) >> key.depth) == 0;
}

using NodeKeyBytes = std::array<uint8_t, kNodeKeySize>;
NodeKeyBytes encode_node_key(uint8_t tag, const NodeKey& key);

enum class RecordType { kBrick, kNode, kHeader, kMetadata };

struct ParsedKey {
  RecordType type;
  NodeKey node;  // bricks and node summaries only
};
// nullopt for a key that is none of the four record kinds.
std::optional<ParsedKey> parse_key(std::span<const uint8_t> key);
// "brick 3-1-2-0", "node 3-1-2-0", "header record", "metadata record" or "unknown key 0x…":
// how messages name a record.
std::string describe_key(std::span<const uint8_t> key);
std::string describe_record(RecordType type, const NodeKey& node);

// ---- Record header (every value starts with it) -------------------------------------------
inline constexpr std::size_t kRecordHeaderSize = 24;
inline constexpr std::size_t kRecordMagicOffset = 0;        // 4 ASCII bytes
inline constexpr std::size_t kRecordMajorOffset = 4;        // u16
inline constexpr std::size_t kRecordMinorOffset = 6;        // u16
inline constexpr std::size_t kRecordCodecOffset = 8;        // u16
inline constexpr std::size_t kRecordReservedOffset = 10;    // u16, 0
inline constexpr std::size_t kRecordRawSizeOffset = 12;     // u32
inline constexpr std::size_t kRecordStoredSizeOffset = 16;  // u32
inline constexpr std::size_t kRecordCrcOffset = 20;         // u32
static_assert(kRecordCrcOffset + 4 == kRecordHeaderSize);

using Magic = std::array<char, 4>;
inline constexpr Magic kBrickMagic{'S', 'V', 'X', 'B'};
inline constexpr Magic kNodeMagic{'S', 'V', 'X', 'N'};
inline constexpr Magic kHeaderMagic{'S', 'V', 'X', 'H'};
inline constexpr Magic kMetadataMagic{'S', 'V', 'X', 'M'};
constexpr const Magic& record_magic(RecordType type) {
  switch (type) {
    case RecordType::kBrick:
      return kBrickMagic;
    case RecordType::kNode:
      return kNodeMagic;
    case RecordType::kHeader:
      return kHeaderMagic;
    case RecordType::kMetadata:
      return kMetadataMagic;
  }
  return kBrickMagic;
}

enum class Codec : uint16_t {
  kNone = 0,    // stored payload == raw payload
  kLzo1x1 = 1,  // LZO1X-1 compressed; decompresses to exactly raw size bytes
};

// ---- Header payload (DatabaseHeader) ------------------------------------------------------
inline constexpr std::size_t kHeaderFormatMajorOffset = 0;      // u16
inline constexpr std::size_t kHeaderFormatMinorOffset = 2;      // u16
inline constexpr std::size_t kHeaderReserved0Offset = 4;        // u32, 0
inline constexpr std::size_t kHeaderDimsOffset = 8;             // 3 × i64: x, y, z
inline constexpr std::size_t kHeaderSpacingOffset = 32;         // 3 × f64: x, y, z
inline constexpr std::size_t kHeaderSourceTypeOffset = 56;      // u8 VoxelType
inline constexpr std::size_t kHeaderValueKindOffset = 57;       // u8 ValueKind
inline constexpr std::size_t kHeaderValueBitsOffset = 58;       // u8: 8 or 16
inline constexpr std::size_t kHeaderReconstructionOffset = 59;  // u8 Reconstruction
inline constexpr std::size_t kHeaderBlockWidthOffset = 60;      // u8 N
inline constexpr std::size_t kHeaderOverlapOffset = 61;         // u8 M
inline constexpr std::size_t kHeaderBrickSizeOffset = 62;       // u16 S or G
inline constexpr std::size_t kHeaderDepthCountOffset = 64;      // u8
inline constexpr std::size_t kHeaderReserved1Offset = 65;       // 7 bytes, 0
inline constexpr std::size_t kHeaderValueOffsetOffset = 72;     // f64
inline constexpr std::size_t kHeaderValueScaleOffset = 80;      // f64
inline constexpr std::size_t kHeaderPayloadSizeV1_0 = 88;       // format 1.0 ends here
inline constexpr std::size_t kHeaderInnerOverlapOffset = 88;    // u8 M of inner levels (1.1)
inline constexpr std::size_t kHeaderReserved2Offset = 89;       // 7 bytes, 0
inline constexpr std::size_t kHeaderPayloadSize = 96;           // format 1.1
static_assert(kHeaderDimsOffset + 3 * 8 == kHeaderSpacingOffset);
static_assert(kHeaderSpacingOffset + 3 * 8 == kHeaderSourceTypeOffset);
static_assert(kHeaderReserved1Offset + 7 == kHeaderValueOffsetOffset);
static_assert(kHeaderValueScaleOffset + 8 == kHeaderPayloadSizeV1_0);
static_assert(kHeaderReserved2Offset + 7 == kHeaderPayloadSize);

inline constexpr uint32_t kMaxBrickSize = 512;  // 8·S³ must fit the record's u32 sizes

// ---- Node summary payload -----------------------------------------------------------------
inline constexpr std::size_t kNodeMinOffset = 0;         // u16
inline constexpr std::size_t kNodeMaxOffset = 2;         // u16
inline constexpr std::size_t kNodeFlagsOffset = 4;       // u32
inline constexpr std::size_t kNodeSplitCountOffset = 8;  // u32
inline constexpr std::size_t kNodeOccupancyOffset = 12;  // 4 × u64, bins 0–63 first
inline constexpr std::size_t kNodePayloadSize = 44;
static_assert(kNodeOccupancyOffset + 4 * 8 == kNodePayloadSize);

// ---- Brick payloads -----------------------------------------------------------------------
inline constexpr std::size_t kPlaneCodeBytes = 4;
constexpr std::size_t value_bytes(int value_bits) {
  return value_bits <= 8 ? 1 : 2;
}
// S³ plane codes, S³ front values, S³ back values: 6 (8-bit) or 8 (16-bit) bytes per voxel.
constexpr std::size_t split_brick_payload_size(std::size_t size, int value_bits) {
  return size * size * size * (kPlaneCodeBytes + 2 * value_bytes(value_bits));
}
// G³ values.
constexpr std::size_t grid_brick_payload_size(std::size_t size, int value_bits) {
  return size * size * size * value_bytes(value_bits);
}
static_assert(split_brick_payload_size(32, 8) == 6 * 32 * 32 * 32);
static_assert(split_brick_payload_size(32, 16) == 8 * 32 * 32 * 32);
static_assert(split_brick_payload_size(kMaxBrickSize, 16) <= UINT32_MAX);

// ---- Berkeley DB parameters ---------------------------------------------------------------
// 8 KiB pages. A compressed brick (tens of KiB) is an overflow item: a chain of pages of its
// own, whose last page is partly empty. With 64 KiB pages that slack was 55–75 % of the bricks'
// bytes (a 17 KB brick alone on a 64 KiB page); with 8 KiB it is 9–20 %, and reads and the
// assembly take the same time (docs/SCALING.md, "Database bytes").
inline constexpr uint32_t kPageSize = 8 * 1024;
inline constexpr uint32_t kWriterCacheBytes = 64u << 20;  // absorbs key-ordered bulk puts
inline constexpr uint32_t kReaderCacheBytes = 16u << 20;  // the renderer keeps its own LRU

}  // namespace svx::dbformat
