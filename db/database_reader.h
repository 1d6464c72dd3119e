#pragma once
// Reads an octree database (docs/FORMAT.md). Opens the Berkeley DB file read-only, so any number
// of processes may read one database at once; one reader is safe to use from several threads.
// Every record is checked (magic, version, length, CRC-32) as it is read; a bad one raises
// FormatError naming the file and the offending key.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/node_key.h"
#include "core/node_summary.h"
#include "core/split_brick.h"
#include "db/database_header.h"

namespace svx {

struct DatabaseStats {
  uint64_t brick_records = 0;
  uint64_t node_records = 0;
  uint64_t stored_bytes = 0;        // record bytes as stored (compressed)
  uint64_t uncompressed_bytes = 0;  // brick payload bytes before LZO
  std::vector<uint64_t> bricks_per_depth;
  std::vector<uint64_t> nodes_per_depth;
  std::vector<std::string> problems;  // one line per bad record, with its key; empty if sound
  // CRC-32 over every record but the header (keys and values, in key order): equal for two
  // databases with the same content, whatever wrote them (the header holds no build-specific
  // bytes either, but is left out so the digest names the octree alone).
  uint32_t content_crc = 0;
};

class DatabaseReader {
 public:
  // Throws IoError if the file cannot be opened, FormatError if it is not an svx database or
  // has an unknown major format version.
  explicit DatabaseReader(const std::filesystem::path& path);
  ~DatabaseReader();
  DatabaseReader(const DatabaseReader&) = delete;
  DatabaseReader& operator=(const DatabaseReader&) = delete;

  const DatabaseHeader& header() const;
  const std::filesystem::path& path() const;

  // nullopt when the node has no brick record (constant nodes, nodes outside the volume).
  std::optional<SplitBrick> split_brick(const NodeKey& key) const;
  std::optional<GridBrick> grid_brick(const NodeKey& key) const;
  std::optional<NodeSummary> node(const NodeKey& key) const;
  // Visits node summaries in key order (depth, z, y, x): all of them, or until `visit` returns
  // false (visit_nodes; one pass of a cursor, coarsest depth first).
  void for_each_node(const std::function<void(const NodeKey&, const NodeSummary&)>& visit) const;
  void visit_nodes(const std::function<bool(const NodeKey&, const NodeSummary&)>& visit) const;
  nlohmann::json metadata() const;

  // Reads and checks every record; never throws for a bad record, lists it instead.
  DatabaseStats scan() const;

  // Every record's key and value as stored (record header included), in key order, until
  // `visit` returns false. Nothing is checked: `svx diff` compares the bytes themselves.
  using RecordVisitor =
      std::function<bool(std::span<const uint8_t> key, std::span<const uint8_t> value)>;
  void for_each_record(const RecordVisitor& visit) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace svx
