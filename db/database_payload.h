#pragma once
// Payload encodings of the database records (docs/FORMAT.md §4–§7): the header, node
// summaries, split and grid bricks. Pure byte transformations; the decoders throw FormatError
// with the problem only (callers add file and key).

#include <cstdint>
#include <exception>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/node_summary.h"
#include "core/split_brick.h"
#include "db/database_header.h"

namespace svx::dbformat {

// Header payload: every DatabaseHeader field at its fixed offset (kHeader*Offset).
std::vector<uint8_t> encode_header_payload(const DatabaseHeader& header);
DatabaseHeader decode_header_payload(std::span<const uint8_t> payload);
// What is wrong with a header, or nullopt if a database may be built with it.
std::optional<std::string> header_problem(const DatabaseHeader& header);

std::vector<uint8_t> encode_node_payload(const NodeSummary& summary);
NodeSummary decode_node_payload(std::span<const uint8_t> payload);

// Values must fit value_bits (≤ 255 for 8-bit databases): throws FormatError otherwise, so a
// value is never silently truncated.
std::vector<uint8_t> encode_split_brick_payload(const SplitBrick& brick, int value_bits);
SplitBrick decode_split_brick_payload(std::span<const uint8_t> payload, int size, int value_bits);
std::vector<uint8_t> encode_grid_brick_payload(const GridBrick& brick, int value_bits);
GridBrick decode_grid_brick_payload(std::span<const uint8_t> payload, int size, int value_bits);

// Whole records (record header checks + payload), as the reader and the writer read them back.
DatabaseHeader read_header_record(std::span<const uint8_t> record);  // also checks the header
NodeSummary read_node_record(std::span<const uint8_t> record);
SplitBrick read_split_brick_record(std::span<const uint8_t> record, const DatabaseHeader& header);
GridBrick read_grid_brick_record(std::span<const uint8_t> record, const DatabaseHeader& header);
nlohmann::json read_metadata_record(std::span<const uint8_t> record);

// Runs f(); a FormatError it throws comes out again prefixed with the file and the record
// ("db.svx: brick 3-1-2-0: CRC-32 mismatch …"), so every message names both.
template <class F>
auto with_record_context(const std::string& path, const std::string& record, F&& f)
    -> decltype(f()) {
  try {
    return f();
  } catch (const FormatError& e) {
    throw FormatError(describe(path, record + ": " + e.what()));
  }
}

}  // namespace svx::dbformat
