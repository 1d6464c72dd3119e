// docs/FORMAT.md and the code agree: every size and offset the spec states is checked here
// against bytes the encoders actually produce.

#include "db/database_format.h"

#include <gtest/gtest.h>

#include <bit>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <vector>

#include "db/database_payload.h"
#include "db/record_codec.h"
#include "tests/db/database_test_support.h"

namespace svx {
namespace {

using namespace dbformat;

TEST(DatabaseFormat, VersionIsOnePointTwo) {
  EXPECT_EQ(format_major(kFormatV1_0), 1);
  EXPECT_EQ(format_minor(kFormatV1_0), 0);
  EXPECT_EQ(format_major(kFormatV1_1), 1);
  EXPECT_EQ(format_minor(kFormatV1_1), 1);
  EXPECT_EQ(format_major(kFormatV1_2), 1);
  EXPECT_EQ(format_minor(kFormatV1_2), 2);
  EXPECT_EQ(kFormatCurrent, kFormatV1_2);
  EXPECT_TRUE(is_known_major(1));
  EXPECT_FALSE(is_known_major(0));
  EXPECT_FALSE(is_known_major(2));
}

TEST(DatabaseFormat, SizesMatchSpec) {
  EXPECT_EQ(kRecordHeaderSize, 24u);
  EXPECT_EQ(kHeaderPayloadSizeV1_0, 88u);
  EXPECT_EQ(kHeaderPayloadSize, 96u);
  EXPECT_EQ(kNodePayloadSize, 44u);
  EXPECT_EQ(kNodeKeySize, 14u);
  EXPECT_EQ(split_brick_payload_size(32, 8), 6u * 32 * 32 * 32);
  EXPECT_EQ(split_brick_payload_size(32, 16), 8u * 32 * 32 * 32);
  EXPECT_EQ(grid_brick_payload_size(32, 8), 32u * 32 * 32);
  EXPECT_EQ(grid_brick_payload_size(32, 16), 2u * 32 * 32 * 32);
  EXPECT_EQ(kPageSize, 8192u);

  DatabaseHeader v1_1;
  v1_1.format_major = 1;
  v1_1.format_minor = 1;
  EXPECT_EQ(encode_header_payload(v1_1).size(), 96u);
  EXPECT_EQ(encode_header_payload(DatabaseHeader{}).size(), 88u);  // format_minor 0: a 1.0 payload
  EXPECT_EQ(encode_node_payload(NodeSummary{}).size(), 44u);
  EXPECT_EQ(encode_split_brick_payload(SplitBrick(32), 8).size(), 196608u);
  EXPECT_EQ(encode_split_brick_payload(SplitBrick(32), 16).size(), 262144u);
  EXPECT_EQ(encode_grid_brick_payload(GridBrick(32), 16).size(), 65536u);
}

TEST(DatabaseFormat, NodeKeyBytesAreBigEndianDepthZYX) {
  const NodeKey key{5, 0x01020304u, 0x0A0B0C0Du, 0x11223344u};  // depth, x, y, z
  const auto brick = encode_node_key(kBrickTag, key);
  const std::array<uint8_t, 14> expected{'B',  5,    0x11, 0x22, 0x33, 0x44, 0x0A,
                                         0x0B, 0x0C, 0x0D, 0x01, 0x02, 0x03, 0x04};
  EXPECT_EQ(brick, expected);
  const auto node = encode_node_key(kNodeTag, key);
  EXPECT_EQ(node[0], 'N');
  EXPECT_TRUE(std::equal(node.begin() + 1, node.end(), brick.begin() + 1));

  const auto parsed = parse_key(brick);
  ASSERT_TRUE(parsed);
  EXPECT_EQ(parsed->type, RecordType::kBrick);
  EXPECT_EQ(parsed->node, key);
  EXPECT_EQ(describe_key(brick), "brick 5-16909060-168496141-287454020");
}

TEST(DatabaseFormat, FixedKeys) {
  EXPECT_EQ(std::string(kHeaderKey), "Hheader");
  EXPECT_EQ(std::string(kMetadataKey), "Mmetadata");
  EXPECT_EQ(parse_key(test::text_key("Hheader"))->type, RecordType::kHeader);
  EXPECT_EQ(parse_key(test::text_key("Mmetadata"))->type, RecordType::kMetadata);
  EXPECT_FALSE(parse_key(test::text_key("Hheade")));
  EXPECT_FALSE(parse_key(test::text_key("B123")));  // brick tag but not 14 bytes
  EXPECT_NE(describe_key(test::text_key("zz")).find("unknown key 0x7a7a"), std::string::npos);
}

TEST(DatabaseFormat, ByteOrderOfKeysIsOctreeOrder) {
  // memcmp order of encoded keys (Berkeley DB's default btree order) == NodeKey's order.
  const auto keys = test::all_keys(3);
  for (std::size_t i = 1; i < keys.size(); ++i) {
    const auto a = encode_node_key(kBrickTag, keys[i - 1]);
    const auto b = encode_node_key(kBrickTag, keys[i]);
    const bool bytes_less = std::memcmp(a.data(), b.data(), a.size()) < 0;
    EXPECT_EQ(bytes_less, keys[i - 1] < keys[i]) << to_string(keys[i]);
  }
  // Tag order: bricks, header, metadata, node summaries.
  EXPECT_LT(kBrickTag, kHeaderTag);
  EXPECT_LT(kHeaderTag, kMetadataTag);
  EXPECT_LT(kMetadataTag, kNodeTag);
}

TEST(DatabaseFormat, RecordHeaderLayout) {
  const std::vector<uint8_t> payload{1, 2, 3, 4, 5};
  const auto record = encode_record(kNodeMagic, payload, Compression::kNever);
  ASSERT_EQ(record.size(), 24u + 5u);
  EXPECT_EQ(std::string(record.begin(), record.begin() + 4), "SVXN");
  EXPECT_EQ(get_le16(&record[4]), 1);    // major
  EXPECT_EQ(get_le16(&record[6]), 2);    // minor
  EXPECT_EQ(get_le16(&record[8]), 0);    // codec none
  EXPECT_EQ(get_le16(&record[10]), 0);   // reserved
  EXPECT_EQ(get_le32(&record[12]), 5u);  // raw size
  EXPECT_EQ(get_le32(&record[16]), 5u);  // stored size
  // CRC-32 over the first 20 bytes, then the stored payload: one pass over bytes 0..19, 24..
  std::vector<uint8_t> covered(record.begin(), record.begin() + 20);
  covered.insert(covered.end(), record.begin() + 24, record.end());
  EXPECT_EQ(get_le32(&record[20]), crc32_of(covered));
  EXPECT_TRUE(std::equal(payload.begin(), payload.end(), record.begin() + 24));
  EXPECT_EQ(decode_record(record, kNodeMagic), payload);
}

TEST(DatabaseFormat, Crc32IsZlibPolynomial) {
  const std::string check = "123456789";
  const std::span<const uint8_t> bytes(reinterpret_cast<const uint8_t*>(check.data()),
                                       check.size());
  EXPECT_EQ(crc32_of(bytes), 0xCBF43926u);  // the standard CRC-32 check value
}

TEST(DatabaseFormat, CompressedRecordUsesLzoCodec) {
  const std::vector<uint8_t> payload(10000, 7);
  const auto record = encode_record(kBrickMagic, payload, Compression::kIfSmaller);
  EXPECT_EQ(get_le16(&record[8]), 1);  // LZO1X-1
  EXPECT_EQ(get_le32(&record[12]), 10000u);
  EXPECT_EQ(get_le32(&record[16]), record.size() - 24);
  EXPECT_LT(record.size(), 200u);
  EXPECT_EQ(decode_record(record, kBrickMagic), payload);
}

TEST(DatabaseFormat, HeaderFieldsAtDocumentedOffsets) {
  DatabaseHeader h;
  h.format_major = 1;
  h.format_minor = 0;
  h.dims = {0x0102030405LL, 7, 9};
  h.spacing = {0.5, 2.0, 3.25};
  h.source_type = VoxelType::kI16;
  h.value_kind = ValueKind::kLabel;
  h.value_bits = 16;
  h.reconstruction = Reconstruction::kLinear;
  h.block_width = 3;
  h.overlap = 1;
  h.brick_size = 0x1234;
  h.depth_count = 6;
  h.value_offset = -1024.0;
  h.value_scale = 0.25;
  const auto p = encode_header_payload(h);
  ASSERT_EQ(p.size(), 88u);
  EXPECT_EQ(get_le16(&p[0]), 1);
  EXPECT_EQ(get_le16(&p[2]), 0);
  EXPECT_EQ(get_le32(&p[4]), 0u);
  EXPECT_EQ(get_le64(&p[8]), 0x0102030405ull);
  EXPECT_EQ(p[8], 0x05);  // little-endian
  EXPECT_EQ(get_le64(&p[16]), 7u);
  EXPECT_EQ(get_le64(&p[24]), 9u);
  EXPECT_EQ(std::bit_cast<double>(get_le64(&p[32])), 0.5);
  EXPECT_EQ(std::bit_cast<double>(get_le64(&p[40])), 2.0);
  EXPECT_EQ(std::bit_cast<double>(get_le64(&p[48])), 3.25);
  EXPECT_EQ(p[56], 3);  // i16
  EXPECT_EQ(p[57], 1);  // label
  EXPECT_EQ(p[58], 16);
  EXPECT_EQ(p[59], 3);  // linear
  EXPECT_EQ(p[60], 3);
  EXPECT_EQ(p[61], 1);
  EXPECT_EQ(p[62], 0x34);
  EXPECT_EQ(p[63], 0x12);
  EXPECT_EQ(p[64], 6);
  for (int i = 65; i < 72; ++i) EXPECT_EQ(p[std::size_t(i)], 0) << i;
  EXPECT_EQ(std::bit_cast<double>(get_le64(&p[72])), -1024.0);
  EXPECT_EQ(std::bit_cast<double>(get_le64(&p[80])), 0.25);
  // A 1.0 payload has no inner overlap: those builds used the leaf overlap at every level.
  DatabaseHeader expected = h;
  expected.inner_overlap = h.overlap;
  EXPECT_EQ(decode_header_payload(p), expected);
}

TEST(DatabaseFormat, HeaderV1_1AppendsInnerOverlap) {
  DatabaseHeader h;
  h.format_major = 1;
  h.format_minor = 1;
  h.dims = {5, 7, 9};
  h.overlap = 2;
  h.inner_overlap = 1;
  const auto p = encode_header_payload(h);
  ASSERT_EQ(p.size(), 96u);
  EXPECT_EQ(get_le16(&p[2]), 1);
  EXPECT_EQ(p[61], 2);
  EXPECT_EQ(p[88], 1);
  for (int i = 89; i < 96; ++i) EXPECT_EQ(p[std::size_t(i)], 0) << i;
  EXPECT_EQ(decode_header_payload(p), h);
  // 1.1 needs its 96 bytes; a later 1.x may append more, which this reader skips.
  EXPECT_THROW(decode_header_payload(std::span(p.data(), 88)), FormatError);
  auto longer = p;
  longer.resize(104, 0xEE);
  put_le16(&longer[2], 2);
  DatabaseHeader later = h;
  later.format_minor = 2;
  EXPECT_EQ(decode_header_payload(longer), later);
}

// Format 1.2 changed no payload: its i16 labels are their own two's-complement values
// (value_offset 0), while a 1.1 file's i16 labels are offset by 32768 (value_offset −32768).
// Both decode to the input's labels.
TEST(DatabaseFormat, SignedLabelsOfOneTwoAndOlderFiles) {
  DatabaseHeader h;
  h.format_major = 1;
  h.format_minor = 2;
  h.dims = {4, 4, 4};
  h.source_type = VoxelType::kI16;
  h.value_kind = ValueKind::kLabel;
  h.value_bits = 16;
  const auto p = encode_header_payload(h);
  ASSERT_EQ(p.size(), 96u);
  const DatabaseHeader v1_2 = decode_header_payload(p);
  EXPECT_TRUE(v1_2.signed_labels());
  EXPECT_EQ(v1_2.source_value(0), 0.0);
  EXPECT_EQ(v1_2.source_value(700), 700.0);
  EXPECT_EQ(v1_2.source_value(65535), -1.0);
  EXPECT_EQ(v1_2.source_value(32768), -32768.0);

  DatabaseHeader old = h;  // as svx wrote i16 labels before 1.2
  old.format_minor = 1;
  old.value_offset = -32768.0;
  const DatabaseHeader v1_1 = decode_header_payload(encode_header_payload(old));
  EXPECT_FALSE(v1_1.signed_labels());
  EXPECT_EQ(v1_1.source_value(32768), 0.0);
  EXPECT_EQ(v1_1.source_value(32767), -1.0);
  EXPECT_EQ(v1_1.source_value(33468), 700.0);

  DatabaseHeader intensity = h;  // i16 intensities keep the order-preserving offset
  intensity.value_kind = ValueKind::kIntensity;
  intensity.value_offset = -32768.0;
  EXPECT_FALSE(intensity.signed_labels());
  EXPECT_EQ(intensity.source_value(0), -32768.0);
}

TEST(DatabaseFormat, NodeFieldsAtDocumentedOffsets) {
  NodeSummary s;
  s.min_value = 0x0102;
  s.max_value = 0x0304;
  s.flags = NodeSummary::kConstant;
  s.split_count = 0xA0B0C0D0u;
  s.occupancy = {1, 2, 3, 0x8000000000000000ull};
  const auto p = encode_node_payload(s);
  ASSERT_EQ(p.size(), 44u);
  EXPECT_EQ(p[0], 0x02);
  EXPECT_EQ(p[1], 0x01);
  EXPECT_EQ(get_le16(&p[2]), 0x0304);
  EXPECT_EQ(get_le32(&p[4]), 1u);
  EXPECT_EQ(get_le32(&p[8]), 0xA0B0C0D0u);
  EXPECT_EQ(get_le64(&p[12]), 1u);
  EXPECT_EQ(get_le64(&p[20]), 2u);
  EXPECT_EQ(get_le64(&p[28]), 3u);
  EXPECT_EQ(p[43], 0x80);
  EXPECT_EQ(decode_node_payload(p), s);
}

TEST(DatabaseFormat, SplitBrickPayloadIsStructureOfArrays) {
  SplitBrick b(2);
  for (std::size_t i = 0; i < b.count(); ++i) {
    b.set(i, 0x11223300u + uint32_t(i), uint16_t(0x100 + i), uint16_t(0x200 + i));
  }
  const auto p16 = encode_split_brick_payload(b, 16);
  ASSERT_EQ(p16.size(), 8u * 8);
  EXPECT_EQ(get_le32(&p16[4 * 3]), 0x11223303u);      // plane code of voxel 3
  EXPECT_EQ(get_le16(&p16[32 + 2 * 5]), 0x105);       // front of voxel 5
  EXPECT_EQ(get_le16(&p16[32 + 16 + 2 * 7]), 0x207);  // back of voxel 7
  EXPECT_EQ(decode_split_brick_payload(p16, 2, 16), b);

  for (std::size_t i = 0; i < b.count(); ++i)
    b.set(i, uint32_t(i), uint16_t(10 + i), uint16_t(20 + i));
  const auto p8 = encode_split_brick_payload(b, 8);
  ASSERT_EQ(p8.size(), 6u * 8);
  EXPECT_EQ(p8[32 + 5], 15);
  EXPECT_EQ(p8[40 + 7], 27);
  EXPECT_EQ(decode_split_brick_payload(p8, 2, 8), b);
}

TEST(DatabaseFormat, VoxelIndexIsXFastest) {
  SplitBrick b(4);
  EXPECT_EQ(b.index(1, 0, 0), 1u);
  EXPECT_EQ(b.index(0, 1, 0), 4u);
  EXPECT_EQ(b.index(0, 0, 1), 16u);
}

TEST(DatabaseFormat, EightBitDatabaseRefusesWideValues) {
  GridBrick g(2);
  g.values()[3] = 256;
  EXPECT_THROW(encode_grid_brick_payload(g, 8), FormatError);
  EXPECT_NO_THROW(encode_grid_brick_payload(g, 16));
}

// Stack garbage left where Berkeley DB 5.3 builds an overflow item's reference (BOVERFLOW):
// different garbage before each put of two otherwise equal writes.
[[gnu::noinline]] void dirty_stack(uint8_t value) {
  volatile uint8_t junk[32768];
  for (std::size_t i = 0; i < sizeof junk; ++i) junk[i] = uint8_t(value + i);
}

std::vector<uint8_t> bytes_of_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class BerkeleyDbBytes : public test::ScratchDir {};

// Two writes of the same records with different stack garbage give byte-identical files, and
// every overflow reference on the leaf pages has its three unused bytes zero — with enough
// records that the btree has internal pages (the walk from the root down to the first leaf).
TEST_F(BerkeleyDbBytes, OverflowReferencesAreZeroedAndEqualPutsGiveEqualFiles) {
  auto write = [&](const std::string& name, uint8_t garbage) {
    BdbFile db(file(name), BdbFile::Mode::kCreate);
    for (uint32_t i = 0; i < 3000; ++i) {
      std::vector<uint8_t> key(14, 0);
      key[0] = 'B';
      for (int b = 0; b < 4; ++b) key[10 + std::size_t(b)] = uint8_t(i >> (24 - 8 * b));
      // Every third value is an overflow item (over a quarter of an 8 KiB page), the rest
      // on-page.
      std::vector<uint8_t> value(i % 3 == 0 ? 3000 + i % 500 : 40, uint8_t(i));
      dirty_stack(uint8_t(garbage + i));
      db.put(key, value);
    }
    db.close();
    return bytes_of_file(file(name));
  };
  const std::vector<uint8_t> a = write("a.db", 0x11), b = write("b.db", 0xa7);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_TRUE(a == b) << "equal records, different stack garbage: the files differ";

  const auto u16 = [&](std::size_t at) { return uint16_t(a[at] | a[at + 1] << 8); };
  const std::size_t page = kPageSize;
  std::size_t internal = 0, overflow_refs = 0, dirty = 0;
  for (std::size_t p = 1; p < a.size() / page; ++p) {
    const std::size_t base = p * page;
    if (a[base + 25] == 3) ++internal;  // P_IBTREE
    if (a[base + 25] != 5) continue;    // P_LBTREE
    for (std::size_t i = 0; i < u16(base + 20); ++i) {
      const std::size_t item = base + u16(base + 26 + 2 * i);
      if ((a[item + 2] & 0x7f) != 3) continue;  // B_OVERFLOW
      ++overflow_refs;
      dirty += (a[item] | a[item + 1] | a[item + 3]) != 0;
    }
  }
  EXPECT_GT(internal, 0u) << "the btree has no internal page: the descent is not exercised";
  EXPECT_EQ(overflow_refs, 1000u);
  EXPECT_EQ(dirty, 0u) << "overflow references with unset bytes";
}

// What EqualPutsInTwoProcesses… runs in a process of its own: this test binary again, with
// SVX_TEST_BDB_WRITE naming the file (disabled: not a test of its own).
TEST_F(BerkeleyDbBytes, DISABLED_WriterProcess) {
  const char* out = std::getenv("SVX_TEST_BDB_WRITE");
  ASSERT_NE(out, nullptr) << "run by EqualPutsInTwoProcessesGiveEqualFilesPastTheWriterCache";
  BdbFile db(out, BdbFile::Mode::kCreate);
  std::mt19937 rng(7);
  uint64_t bytes = 0;
  for (uint32_t i = 0; bytes < uint64_t(kWriterCacheBytes) * 5 / 4; ++i) {
    // Keys out of order and values of every size: on-page summaries and bricks of one to four
    // overflow pages.
    const uint32_t id = uint32_t(rng());
    std::vector<uint8_t> key(14, 0);
    key[0] = i % 2 ? 'B' : 'N';
    for (int b = 0; b < 4; ++b) key[10 + std::size_t(b)] = uint8_t(id >> (24 - 8 * b));
    std::vector<uint8_t> value(i % 2 ? 2000 + rng() % 30000 : 60);
    for (auto& v : value) v = uint8_t(rng());
    db.put(key, value);
    bytes += value.size();
  }
  db.close();
}

// Past the writer's cache (kWriterCacheBytes) Berkeley DB evicts pages and reuses their memory
// for new ones, whose unused tails (the last page of each brick's overflow chain, say) keep
// bytes of the page that was there before — which page, depended on the file id Berkeley DB
// makes for a new file: two svx-build runs writing the same 100 MB database differed in 2.6 MB
// of such tails until the writer fixed the id while writing. Within one process (or a fork)
// the files came out equal even so: each is written by a fresh process.
TEST_F(BerkeleyDbBytes, EqualPutsInTwoProcessesGiveEqualFilesPastTheWriterCache) {
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  for (const char* name : {"a.db", "b.db"}) {
    const std::string command =
        "SVX_TEST_BDB_WRITE='" + file(name).string() + "' '" + self +
        "' --gtest_also_run_disabled_tests"
        " --gtest_filter=BerkeleyDbBytes.DISABLED_WriterProcess > /dev/null";
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
  }
  const std::vector<uint8_t> a = bytes_of_file(file("a.db")), b = bytes_of_file(file("b.db"));
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), std::size_t(kWriterCacheBytes));
  std::size_t differing = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differing += a[i] != b[i];
  EXPECT_EQ(differing, 0u) << "equal puts past the writer's cache: the files differ";
}

}  // namespace
}  // namespace svx
