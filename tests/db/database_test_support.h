#pragma once
// Shared fixtures of the database tests: a scratch directory, headers, deterministic random
// bricks, and raw record access (through the same Berkeley DB wrapper the writer uses) to
// corrupt a committed file on purpose.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/node_key.h"
#include "core/split_brick.h"
#include "db/database_bdb.h"
#include "db/database_format.h"
#include "db/database_header.h"

namespace svx::test {

class ScratchDir : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (std::filesystem::temp_directory_path() / "svx-db-test-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  std::filesystem::path file(const std::string& name) const { return dir_ / name; }

  std::filesystem::path dir_;
};

inline DatabaseHeader make_header(Reconstruction reconstruction, int value_bits, int brick_size = 8,
                                  int depth_count = 3) {
  DatabaseHeader h;
  h.dims = {100, 90, 80};
  h.spacing = {0.5, 0.75, 1.25};
  h.source_type = value_bits == 8 ? VoxelType::kU8 : VoxelType::kU16;
  h.value_kind = ValueKind::kIntensity;
  h.value_bits = uint8_t(value_bits);
  h.reconstruction = reconstruction;
  h.block_width = reconstruction == Reconstruction::kSplit ? 2 : 1;
  h.overlap = 2;
  h.brick_size = uint16_t(brick_size);
  h.depth_count = uint8_t(depth_count);
  return h;
}

// Seed derived from the key, so any process can regenerate the brick of any key.
inline uint32_t key_seed(const NodeKey& k, uint32_t salt = 0) {
  return salt * 2654435761u + k.depth * 1000003u + k.x * 7919u + k.y * 104729u + k.z * 15485863u;
}

inline SplitBrick random_split_brick(int size, int value_bits, uint32_t seed) {
  std::mt19937 rng(seed);
  const uint32_t mask = value_bits == 8 ? 0xFFu : 0xFFFFu;
  SplitBrick brick(size);
  for (std::size_t i = 0; i < brick.count(); ++i) {
    brick.set(i, uint32_t(rng()), uint16_t(rng() & mask), uint16_t(rng() & mask));
  }
  return brick;
}

inline GridBrick random_grid_brick(int size, int value_bits, uint32_t seed) {
  std::mt19937 rng(seed);
  const uint32_t mask = value_bits == 8 ? 0xFFu : 0xFFFFu;
  GridBrick brick(size);
  for (auto& v : brick.values()) v = uint16_t(rng() & mask);
  return brick;
}

// Every key of a full octree of `depth_count` levels.
inline std::vector<NodeKey> all_keys(int depth_count) {
  std::vector<NodeKey> keys;
  for (uint32_t d = 0; d < uint32_t(depth_count); ++d) {
    const uint32_t n = 1u << d;
    for (uint32_t z = 0; z < n; ++z)
      for (uint32_t y = 0; y < n; ++y)
        for (uint32_t x = 0; x < n; ++x) keys.push_back({d, x, y, z});
  }
  return keys;
}

inline std::vector<uint8_t> brick_key(const NodeKey& k) {
  const auto bytes = dbformat::encode_node_key(dbformat::kBrickTag, k);
  return {bytes.begin(), bytes.end()};
}
inline std::vector<uint8_t> node_key(const NodeKey& k) {
  const auto bytes = dbformat::encode_node_key(dbformat::kNodeTag, k);
  return {bytes.begin(), bytes.end()};
}
inline std::vector<uint8_t> text_key(std::string_view text) {
  return {text.begin(), text.end()};
}

inline std::vector<uint8_t> raw_record(const std::filesystem::path& path,
                                       const std::vector<uint8_t>& key) {
  dbformat::BdbFile db(path, dbformat::BdbFile::Mode::kReadOnly);
  auto value = db.get(key);
  if (!value) return {};
  auto bytes = value->bytes();
  return {bytes.begin(), bytes.end()};
}

// Rewrites one record of a committed database in place; `edit` returning false deletes it.
inline void edit_record(const std::filesystem::path& path, const std::vector<uint8_t>& key,
                        const std::function<bool(std::vector<uint8_t>&)>& edit) {
  dbformat::BdbFile db(path, dbformat::BdbFile::Mode::kUpdate);
  auto value = db.get(key);
  ASSERT_TRUE(value.has_value());
  std::vector<uint8_t> bytes(value->bytes().begin(), value->bytes().end());
  if (edit(bytes)) {
    db.put(key, bytes);
  } else {
    db.remove(key);
  }
  db.close();
}

}  // namespace svx::test
