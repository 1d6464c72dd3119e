#pragma once
// Brick and node-summary records as bytes, exactly as the database stores them (docs/FORMAT.md
// §3–5): what a build rank writes into its checkpoint files and the merge puts into the database
// unchanged (DatabaseWriter::put_record), so a brick is compressed and checksummed once.

#include <cstdint>
#include <span>
#include <vector>

#include "core/node_summary.h"
#include "core/split_brick.h"
#include "db/database_header.h"

namespace svx {

enum class RecordKind : uint8_t {
  kBrick = 1,
  kNode = 2,
};

std::vector<uint8_t> encode_split_brick_record(const SplitBrick& brick, int value_bits);
std::vector<uint8_t> encode_grid_brick_record(const GridBrick& brick, int value_bits);
std::vector<uint8_t> encode_node_record(const NodeSummary& summary);

// Check the record (magic, version, sizes, CRC, LZO) and decode; FormatError when it is bad.
SplitBrick decode_split_brick_record(std::span<const uint8_t> record, const DatabaseHeader& header);
GridBrick decode_grid_brick_record(std::span<const uint8_t> record, const DatabaseHeader& header);
NodeSummary decode_node_record(std::span<const uint8_t> record);

}  // namespace svx
