// What the writer puts, the reader gets back bit for bit: bricks of both reconstructions and
// both value widths, node summaries, metadata, the header; and compression behaves.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "db/database_reader.h"
#include "db/database_writer.h"
#include "db/record_codec.h"
#include "tests/db/database_test_support.h"

namespace svx {
namespace {

using test::ScratchDir;

class DatabaseRoundTrip : public ScratchDir {};

TEST_F(DatabaseRoundTrip, SplitBricksAtBothWidths) {
  for (int bits : {8, 16}) {
    const auto path = file(fmt::format("split{}.svxdb", bits));
    const auto header = test::make_header(Reconstruction::kSplit, bits);
    const auto keys = test::all_keys(header.depth_count);
    {
      DatabaseWriter writer(path, header, false);
      for (const auto& k : keys)
        writer.put_split_brick(k, test::random_split_brick(8, bits, test::key_seed(k)));
      // The writer reads back what it has put (inner levels are built from their children).
      EXPECT_EQ(*writer.get_split_brick(keys[5]),
                test::random_split_brick(8, bits, test::key_seed(keys[5])));
      EXPECT_FALSE(writer.get_split_brick({3, 0, 0, 0}));  // below the leaves: absent
      writer.commit();
    }
    DatabaseReader reader(path);
    EXPECT_EQ(reader.header().value_bits, bits);
    for (const auto& k : keys) {
      const auto brick = reader.split_brick(k);
      ASSERT_TRUE(brick) << to_string(k);
      EXPECT_EQ(*brick, test::random_split_brick(8, bits, test::key_seed(k))) << to_string(k);
    }
    const auto stats = reader.scan();
    EXPECT_TRUE(stats.problems.empty());
    EXPECT_EQ(stats.brick_records, keys.size());
    EXPECT_EQ(stats.bricks_per_depth, (std::vector<uint64_t>{1, 8, 64}));
    EXPECT_EQ(stats.uncompressed_bytes, keys.size() * dbformat::split_brick_payload_size(8, bits));
  }
}

TEST_F(DatabaseRoundTrip, GridBricksAtBothWidths) {
  for (auto reconstruction : {Reconstruction::kNearest, Reconstruction::kLinear}) {
    for (int bits : {8, 16}) {
      const auto path = file(fmt::format("grid{}-{}.svxdb", int(reconstruction), bits));
      const auto header = test::make_header(reconstruction, bits, 16, 2);
      const auto keys = test::all_keys(2);
      {
        DatabaseWriter writer(path, header, false);
        for (const auto& k : keys)
          writer.put_grid_brick(k, test::random_grid_brick(16, bits, test::key_seed(k)));
        writer.commit();
      }
      DatabaseReader reader(path);
      EXPECT_EQ(reader.header().reconstruction, reconstruction);
      for (const auto& k : keys) {
        EXPECT_EQ(*reader.grid_brick(k), test::random_grid_brick(16, bits, test::key_seed(k)));
      }
      // A grid database holds no split bricks: asking for one is a usage error, not "absent".
      EXPECT_THROW(reader.split_brick(keys[0]), FormatError);
    }
  }
}

TEST_F(DatabaseRoundTrip, HeaderComesBackWithFormatVersion) {
  const auto path = file("header.svxdb");
  auto header = test::make_header(Reconstruction::kSplit, 16, 32, 5);
  header.value_offset = -1024.0;
  header.value_scale = 0.5;
  header.source_type = VoxelType::kI16;
  header.value_kind = ValueKind::kLabel;
  {
    DatabaseWriter writer(path, header, false);
    EXPECT_EQ(writer.header().format_major, 1);
    writer.commit();
  }
  DatabaseReader reader(path);
  header.format_major = 1;
  header.format_minor = 2;
  EXPECT_EQ(reader.header(), header);
  EXPECT_EQ(reader.path(), path);
  EXPECT_EQ(reader.header().node_width(0), 32 * 2 * 16);
}

TEST_F(DatabaseRoundTrip, NodeSummariesInKeyOrder) {
  const auto path = file("nodes.svxdb");
  const auto header = test::make_header(Reconstruction::kSplit, 8);
  auto keys = test::all_keys(header.depth_count);
  auto summary_of = [](const NodeKey& k) {
    NodeSummary s;
    s.add(uint16_t(k.x * 10 + 1), 8);
    s.add(uint16_t(200 + k.z), 8);
    s.split_count = k.y * 1000u + k.depth;
    s.flags = (k.x == k.y) ? NodeSummary::kConstant : 0u;
    return s;
  };
  {
    DatabaseWriter writer(path, header, false);
    // Put in reverse order: the database orders records by key, not by arrival.
    for (auto it = keys.rbegin(); it != keys.rend(); ++it) writer.put_node(*it, summary_of(*it));
    writer.commit();
  }
  DatabaseReader reader(path);
  EXPECT_EQ(*reader.node(keys[9]), summary_of(keys[9]));
  EXPECT_FALSE(reader.node({1, 5, 0, 0}));    // outside the octree
  EXPECT_FALSE(reader.node({40, 0, 0, 0}));   // depth past the key's range
  EXPECT_FALSE(reader.split_brick(keys[0]));  // no brick records at all
  std::vector<NodeKey> visited;
  reader.for_each_node([&](const NodeKey& k, const NodeSummary& s) {
    EXPECT_EQ(s, summary_of(k)) << to_string(k);
    visited.push_back(k);
  });
  EXPECT_EQ(visited, keys);  // all_keys is in (depth, z, y, x) order
  const auto stats = reader.scan();
  EXPECT_EQ(stats.node_records, keys.size());
  EXPECT_EQ(stats.nodes_per_depth, (std::vector<uint64_t>{1, 8, 64}));
}

TEST_F(DatabaseRoundTrip, Metadata) {
  const auto path = file("meta.svxdb");
  nlohmann::json meta = {
      {"build", {{"separation_threshold", 10}, {"kmeans", "exact"}}},
      {"histogram", std::vector<uint64_t>(256, 12345)},
      {"transfer_function", {{"points", {{0, 0.0}, {255, 1.0}}}}},
      {"note", "grüße, ünïcödé"},
  };
  {
    DatabaseWriter writer(path, test::make_header(Reconstruction::kSplit, 8), false);
    writer.put_metadata(meta);
    writer.commit();
  }
  DatabaseReader reader(path);
  EXPECT_EQ(reader.metadata(), meta);
  // The repetitive histogram compresses.
  const auto record = test::raw_record(path, test::text_key(dbformat::kMetadataKey));
  EXPECT_EQ(dbformat::parse_record_header(record).codec, dbformat::Codec::kLzo1x1);
  EXPECT_TRUE(reader.scan().problems.empty());
}

TEST_F(DatabaseRoundTrip, MissingMetadataIsEmptyObject) {
  const auto path = file("nometa.svxdb");
  {
    DatabaseWriter writer(path, test::make_header(Reconstruction::kSplit, 8), false);
    writer.commit();
  }
  EXPECT_EQ(DatabaseReader(path).metadata(), nlohmann::json::object());
}

TEST_F(DatabaseRoundTrip, ConstantBricksCompressRandomOnesStoreRaw) {
  const auto path = file("compress.svxdb");
  const auto header = test::make_header(Reconstruction::kSplit, 16, 32, 2);
  SplitBrick constant(32);
  for (std::size_t i = 0; i < constant.count(); ++i) constant.set(i, 0, 1000, 1000);
  constant.set(17, 0x12345, 1000, 3000);  // "constant-ish": one split voxel
  const auto random = test::random_split_brick(32, 16, 99);
  {
    DatabaseWriter writer(path, header, false);
    writer.put_split_brick({0, 0, 0, 0}, constant);
    writer.put_split_brick({1, 1, 0, 0}, random);
    writer.commit();
  }
  const std::size_t raw = dbformat::split_brick_payload_size(32, 16);
  const auto c = test::raw_record(path, test::brick_key({0, 0, 0, 0}));
  const auto c_header = dbformat::parse_record_header(c);
  EXPECT_EQ(c_header.codec, dbformat::Codec::kLzo1x1);
  EXPECT_EQ(c_header.raw_size, raw);
  EXPECT_LT(c.size(), raw / 50);  // far below 262144 bytes

  const auto r = test::raw_record(path, test::brick_key({1, 1, 0, 0}));
  EXPECT_EQ(dbformat::parse_record_header(r).codec, dbformat::Codec::kNone);
  EXPECT_EQ(r.size(), raw + dbformat::kRecordHeaderSize);

  DatabaseReader reader(path);
  EXPECT_EQ(*reader.split_brick({0, 0, 0, 0}), constant);
  EXPECT_EQ(*reader.split_brick({1, 1, 0, 0}), random);
  const auto stats = reader.scan();
  EXPECT_EQ(stats.uncompressed_bytes, 2 * raw);
  EXPECT_LT(stats.stored_bytes, 2 * raw);
}

TEST_F(DatabaseRoundTrip, ReplacingARecord) {
  const auto path = file("replace.svxdb");
  const auto header = test::make_header(Reconstruction::kSplit, 8);
  {
    DatabaseWriter writer(path, header, false);
    writer.put_split_brick({1, 1, 1, 1}, test::random_split_brick(8, 8, 1));
    writer.put_split_brick({1, 1, 1, 1}, test::random_split_brick(8, 8, 2));
    writer.commit();
  }
  DatabaseReader reader(path);
  EXPECT_EQ(*reader.split_brick({1, 1, 1, 1}), test::random_split_brick(8, 8, 2));
  EXPECT_EQ(reader.scan().brick_records, 1u);
}

TEST_F(DatabaseRoundTrip, WriterRefusesBadPuts) {
  const auto path = file("bad.svxdb");
  DatabaseWriter writer(path, test::make_header(Reconstruction::kSplit, 8), false);
  EXPECT_THROW(writer.put_split_brick({0, 0, 0, 0}, SplitBrick(4)), FormatError);  // wrong size
  EXPECT_THROW(writer.put_split_brick({1, 2, 0, 0}, SplitBrick(8)), FormatError);  // x ≥ 2^1
  EXPECT_THROW(writer.put_node({3, 0, 0, 0}, NodeSummary{}), FormatError);         // depth ≥ 3
  EXPECT_THROW(writer.put_grid_brick({0, 0, 0, 0}, GridBrick(8)), FormatError);    // split db
  SplitBrick wide(8);
  wide.set(3, 0, 300, 0);  // does not fit 8 bits
  try {
    writer.put_split_brick({2, 1, 2, 3}, wide);
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("2-1-2-3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("300"), std::string::npos) << e.what();
  }
}

TEST_F(DatabaseRoundTrip, WriterRefusesBadHeader) {
  auto header = test::make_header(Reconstruction::kSplit, 8);
  header.value_bits = 12;
  EXPECT_THROW(DatabaseWriter(file("h.svxdb"), header, false), FormatError);
  header = test::make_header(Reconstruction::kSplit, 8);
  header.depth_count = 0;
  EXPECT_THROW(DatabaseWriter(file("h.svxdb"), header, false), FormatError);
  EXPECT_FALSE(std::filesystem::exists(file("h.svxdb.partial")));
}

}  // namespace
}  // namespace svx
