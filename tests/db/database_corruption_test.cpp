// Damaged databases give a FormatError that names the file and the offending record, one
// distinct message per check; scan() lists the problems instead of throwing.

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "db/database_reader.h"
#include "db/database_writer.h"
#include "db/record_codec.h"
#include "tests/db/database_test_support.h"

namespace svx {
namespace {

using namespace dbformat;

class DatabaseCorruption : public test::ScratchDir {
 protected:
  void SetUp() override {
    ScratchDir::SetUp();
    path_ = file("db.svxdb");
    DatabaseWriter writer(path_, test::make_header(Reconstruction::kSplit, 8, 8, 3), false);
    for (const auto& k : test::all_keys(3)) {
      writer.put_split_brick(k, test::random_split_brick(8, 8, test::key_seed(k)));
      writer.put_node(k, NodeSummary{});
    }
    // One compressible brick, to corrupt LZO data behind a valid CRC.
    writer.put_split_brick(kConstantKey, SplitBrick(8));
    writer.put_metadata(nlohmann::json{{"histogram", std::vector<int>(100, 1)}});
    writer.commit();
  }

  // Expects `read` to throw FormatError whose message names the file and contains `needles`.
  template <class F>
  void expect_format_error(F&& read, std::initializer_list<std::string> needles) {
    try {
      read();
      ADD_FAILURE() << "expected FormatError";
    } catch (const FormatError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(path_.string()), std::string::npos) << message;
      for (const auto& needle : needles) {
        EXPECT_NE(message.find(needle), std::string::npos)
            << "'" << needle << "' not in: " << message;
      }
    }
  }

  static constexpr NodeKey kKey{2, 1, 3, 0};  // "2-1-3-0"
  static constexpr NodeKey kConstantKey{2, 3, 3, 3};
  std::filesystem::path path_;
};

TEST_F(DatabaseCorruption, FlippedPayloadByteFailsCrc) {
  test::edit_record(path_, test::brick_key(kKey), [](std::vector<uint8_t>& r) {
    r[kRecordHeaderSize + 100] ^= 0x40;
    return true;
  });
  DatabaseReader reader(path_);
  expect_format_error([&] { reader.split_brick(kKey); }, {"brick 2-1-3-0", "CRC-32 mismatch"});
  // Other bricks are unaffected.
  EXPECT_TRUE(reader.split_brick({2, 0, 3, 0}).has_value());
}

TEST_F(DatabaseCorruption, FlippedHeaderByteFailsCrc) {
  test::edit_record(path_, test::brick_key(kKey), [](std::vector<uint8_t>& r) {
    r[kRecordRawSizeOffset] ^= 0x01;
    return true;
  });
  expect_format_error([&] { DatabaseReader(path_).split_brick(kKey); }, {"2-1-3-0", "CRC-32"});
}

TEST_F(DatabaseCorruption, TruncatedRecord) {
  test::edit_record(path_, test::brick_key(kKey), [](std::vector<uint8_t>& r) {
    r.resize(r.size() - 10);
    return true;
  });
  expect_format_error([&] { DatabaseReader(path_).split_brick(kKey); },
                      {"2-1-3-0", "truncated record"});
}

TEST_F(DatabaseCorruption, RecordShorterThanItsHeader) {
  test::edit_record(path_, test::node_key(kKey), [](std::vector<uint8_t>& r) {
    r.resize(10);
    return true;
  });
  expect_format_error([&] { DatabaseReader(path_).node(kKey); }, {"node 2-1-3-0", "too short"});
}

TEST_F(DatabaseCorruption, WrongMagic) {
  // A node record stored under a brick key: the CRC is fine, the magic is not.
  const auto node_record = test::raw_record(path_, test::node_key(kKey));
  test::edit_record(path_, test::brick_key(kKey), [&](std::vector<uint8_t>& r) {
    r = node_record;
    return true;
  });
  expect_format_error([&] { DatabaseReader(path_).split_brick(kKey); },
                      {"2-1-3-0", "wrong record magic 'SVXN'", "expected 'SVXB'"});
}

TEST_F(DatabaseCorruption, UnknownMajorVersionInRecord) {
  test::edit_record(path_, test::brick_key(kKey), [](std::vector<uint8_t>& r) {
    put_le16(&r[kRecordMajorOffset], 7);
    reseal_record(r);
    return true;
  });
  expect_format_error([&] { DatabaseReader(path_).split_brick(kKey); },
                      {"2-1-3-0", "unknown format major version 7"});
}

TEST_F(DatabaseCorruption, UnknownMajorVersionInHeader) {
  test::edit_record(path_, test::text_key(kHeaderKey), [](std::vector<uint8_t>& r) {
    put_le16(&r[kRecordHeaderSize + kHeaderFormatMajorOffset], 2);
    reseal_record(r);
    return true;
  });
  expect_format_error([&] { DatabaseReader{path_}; },
                      {"header record", "unknown format major version 2"});
}

TEST_F(DatabaseCorruption, UnknownMajorVersionInHeaderRecordFraming) {
  test::edit_record(path_, test::text_key(kHeaderKey), [](std::vector<uint8_t>& r) {
    put_le16(&r[kRecordMajorOffset], 3);
    put_le16(&r[kRecordMinorOffset], 1);
    reseal_record(r);
    return true;
  });
  expect_format_error([&] { DatabaseReader{path_}; },
                      {"header record", "unknown format major version 3.1"});
}

TEST_F(DatabaseCorruption, HeaderPayloadDisagreesWithItsFraming) {
  test::edit_record(path_, test::text_key(kHeaderKey), [](std::vector<uint8_t>& r) {
    put_le16(&r[kRecordMinorOffset], 4);  // a 1.4 record around a 1.2 header payload
    reseal_record(r);
    return true;
  });
  expect_format_error([&] { DatabaseReader{path_}; },
                      {"header record", "header payload says format 1.2, its record header 1.4"});
}

TEST_F(DatabaseCorruption, InvalidHeaderField) {
  test::edit_record(path_, test::text_key(kHeaderKey), [](std::vector<uint8_t>& r) {
    r[kRecordHeaderSize + kHeaderValueBitsOffset] = 12;
    reseal_record(r);
    return true;
  });
  expect_format_error([&] { DatabaseReader{path_}; }, {"header record", "value width 12"});
}

TEST_F(DatabaseCorruption, MissingHeaderRecord) {
  test::edit_record(path_, test::text_key(kHeaderKey), [](std::vector<uint8_t>&) { return false; });
  expect_format_error([&] { DatabaseReader{path_}; }, {"not a complete svx database"});
}

TEST_F(DatabaseCorruption, BadLzoStreamBehindValidCrc) {
  test::edit_record(path_, test::brick_key(kConstantKey), [](std::vector<uint8_t>& r) {
    EXPECT_EQ(get_le16(&r[kRecordCodecOffset]), uint16_t(Codec::kLzo1x1));
    r.resize(r.size() - 3);  // cut the stream's end marker off, then make the sizes agree
    put_le32(&r[kRecordStoredSizeOffset], uint32_t(r.size() - kRecordHeaderSize));
    reseal_record(r);
    return true;
  });
  expect_format_error([&] { DatabaseReader(path_).split_brick(kConstantKey); },
                      {"2-3-3-3", "LZO payload does not decompress"});
}

TEST_F(DatabaseCorruption, WrongPayloadSizeBehindValidCrc) {
  test::edit_record(path_, test::brick_key(kKey), [](std::vector<uint8_t>& r) {
    r = encode_record(kBrickMagic, std::vector<uint8_t>(100, 1), Compression::kNever);
    return true;
  });
  expect_format_error([&] { DatabaseReader(path_).split_brick(kKey); },
                      {"2-1-3-0", "payload is 100 bytes", "3072 bytes"});
}

TEST_F(DatabaseCorruption, UnknownCodec) {
  test::edit_record(path_, test::brick_key(kKey), [](std::vector<uint8_t>& r) {
    put_le16(&r[kRecordCodecOffset], 9);
    reseal_record(r);
    return true;
  });
  expect_format_error([&] { DatabaseReader(path_).split_brick(kKey); },
                      {"2-1-3-0", "unknown payload codec 9"});
}

TEST_F(DatabaseCorruption, ScanListsProblemsInsteadOfThrowing) {
  test::edit_record(path_, test::brick_key(kKey), [](std::vector<uint8_t>& r) {
    r[kRecordHeaderSize + 5] ^= 1;
    return true;
  });
  test::edit_record(path_, test::node_key({1, 1, 0, 1}), [](std::vector<uint8_t>& r) {
    r.resize(r.size() - 1);
    return true;
  });
  {
    dbformat::BdbFile db(path_, dbformat::BdbFile::Mode::kUpdate);
    db.put(test::text_key("Zjunk"), std::vector<uint8_t>{1, 2, 3});
    db.put(test::brick_key({1, 4, 0, 0}),
           encode_record(kBrickMagic, std::vector<uint8_t>(3072, 0), Compression::kIfSmaller));
    db.close();
  }
  DatabaseReader reader(path_);
  DatabaseStats stats;
  ASSERT_NO_THROW(stats = reader.scan());
  ASSERT_EQ(stats.problems.size(), 4u) << ::testing::PrintToString(stats.problems);
  auto listed = [&](const std::string& a, const std::string& b) {
    for (const auto& p : stats.problems) {
      if (p.find(a) != std::string::npos && p.find(b) != std::string::npos) return true;
    }
    return false;
  };
  EXPECT_TRUE(listed("brick 2-1-3-0", "CRC-32 mismatch"));
  EXPECT_TRUE(listed("node 1-1-0-1", "truncated record"));
  EXPECT_TRUE(listed("unknown key 0x5a6a756e6b", "unknown record key"));
  EXPECT_TRUE(listed("brick 1-4-0-0", "outside the octree"));
  EXPECT_EQ(stats.node_records, 73u);
  EXPECT_EQ(stats.brick_records, 74u);  // 73 + the brick outside the octree
}

TEST_F(DatabaseCorruption, ForEachNodeReportsBadSummary) {
  test::edit_record(path_, test::node_key({1, 1, 0, 1}), [](std::vector<uint8_t>& r) {
    r[kRecordHeaderSize] ^= 1;
    return true;
  });
  DatabaseReader reader(path_);
  expect_format_error([&] { reader.for_each_node([](const NodeKey&, const NodeSummary&) {}); },
                      {"node 1-1-0-1", "CRC"});
}

TEST_F(DatabaseCorruption, NotABerkeleyDbFile) {
  const auto junk = file("junk.svxdb");
  std::ofstream(junk) << std::string(100000, 'x');
  try {
    DatabaseReader reader(junk);
    FAIL() << "expected an error";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find(junk.string()), std::string::npos) << e.what();
  }
  EXPECT_THROW(DatabaseReader(file("absent.svxdb")), IoError);
}

}  // namespace
}  // namespace svx
