#include "db/record_bytes.h"

#include "db/database_format.h"
#include "db/database_payload.h"
#include "db/record_codec.h"

namespace svx {

using namespace dbformat;

std::vector<uint8_t> encode_split_brick_record(const SplitBrick& brick, int value_bits) {
  return encode_record(kBrickMagic, encode_split_brick_payload(brick, value_bits),
                       Compression::kIfSmaller);
}

std::vector<uint8_t> encode_grid_brick_record(const GridBrick& brick, int value_bits) {
  return encode_record(kBrickMagic, encode_grid_brick_payload(brick, value_bits),
                       Compression::kIfSmaller);
}

std::vector<uint8_t> encode_node_record(const NodeSummary& summary) {
  // 44 bytes: compression would save little and cost a decompression per node visit.
  return encode_record(kNodeMagic, encode_node_payload(summary), Compression::kNever);
}

SplitBrick decode_split_brick_record(std::span<const uint8_t> record,
                                     const DatabaseHeader& header) {
  return read_split_brick_record(record, header);
}

GridBrick decode_grid_brick_record(std::span<const uint8_t> record, const DatabaseHeader& header) {
  return read_grid_brick_record(record, header);
}

NodeSummary decode_node_record(std::span<const uint8_t> record) {
  return read_node_record(record);
}

}  // namespace svx
