#pragma once
// Writes an octree database (docs/FORMAT.md) into one Berkeley DB file. The file is built under
// "<path>.partial" and renamed to <path> only by commit(), after a sync: a database that exists
// under its final name is complete. Single writer; records may be put in any order.

#include <filesystem>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <span>

#include "core/node_key.h"
#include "core/node_summary.h"
#include "core/split_brick.h"
#include "db/database_header.h"
#include "db/record_bytes.h"

namespace svx {

class DatabaseWriter {
 public:
  // Throws IoError if <path> exists and !overwrite, or the partial file cannot be created.
  // A stale "<path>.partial" from an earlier crashed run is replaced.
  DatabaseWriter(const std::filesystem::path& path, const DatabaseHeader& header, bool overwrite);
  // Without commit(): closes and removes the partial file; <path> is untouched.
  ~DatabaseWriter();
  DatabaseWriter(const DatabaseWriter&) = delete;
  DatabaseWriter& operator=(const DatabaseWriter&) = delete;

  const DatabaseHeader& header() const;

  // Bricks are LZO-compressed and checksummed; a key already present is replaced.
  void put_split_brick(const NodeKey& key, const SplitBrick& brick);
  void put_grid_brick(const NodeKey& key, const GridBrick& brick);
  void put_node(const NodeKey& key, const NodeSummary& summary);
  // A record already encoded by db/record_bytes.h (a build checkpoint); checked, then stored as is.
  void put_record(const NodeKey& key, RecordKind kind, std::span<const uint8_t> record);
  // The two halves of put_record, for a bulk writer that checks records on several threads and
  // puts them on one: check_record is safe to call concurrently (it reads only the header given
  // at construction) and throws FormatError naming the database and the record; the checked
  // record refers to the caller's bytes, which must outlive the put.
  struct CheckedRecord {
    NodeKey key;
    RecordKind kind = RecordKind::kNode;
    std::span<const uint8_t> bytes;
    uint32_t crc = 0;  // its header's CRC-32 (over every other byte of the record)
  };
  CheckedRecord check_record(const NodeKey& key, RecordKind kind,
                             std::span<const uint8_t> record) const;
  void put_record(const CheckedRecord& record);
  // Build parameters, value histogram, default transfer function (UTF-8 JSON).
  void put_metadata(const nlohmann::json& metadata);

  // Reads back what was put (inner levels are built from their children).
  std::optional<SplitBrick> get_split_brick(const NodeKey& key) const;
  std::optional<GridBrick> get_grid_brick(const NodeKey& key) const;

  // Writes the header record, syncs, closes and atomically renames to the final path.
  void commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace svx
