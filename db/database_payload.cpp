// Node summary and brick payloads (docs/FORMAT.md §4–§5). Bricks keep the in-memory
// structure-of-arrays order on disk, so encoding is a straight copy per array and LZO sees
// long runs of similar bytes (all plane codes together, then all fronts, then all backs).

#include "db/database_payload.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "db/database_format.h"
#include "db/record_codec.h"

namespace svx::dbformat {

std::vector<uint8_t> encode_node_payload(const NodeSummary& s) {
  std::vector<uint8_t> out(kNodePayloadSize, 0);
  uint8_t* p = out.data();
  put_le16(p + kNodeMinOffset, s.min_value);
  put_le16(p + kNodeMaxOffset, s.max_value);
  put_le32(p + kNodeFlagsOffset, s.flags);
  put_le32(p + kNodeSplitCountOffset, s.split_count);
  for (std::size_t i = 0; i < 4; ++i) put_le64(p + kNodeOccupancyOffset + 8 * i, s.occupancy[i]);
  return out;
}

NodeSummary decode_node_payload(std::span<const uint8_t> payload) {
  if (payload.size() != kNodePayloadSize) {
    throw FormatError(fmt::format("node summary payload is {} bytes, expected {}", payload.size(),
                                  kNodePayloadSize));
  }
  const uint8_t* p = payload.data();
  NodeSummary s;
  s.min_value = get_le16(p + kNodeMinOffset);
  s.max_value = get_le16(p + kNodeMaxOffset);
  s.flags = get_le32(p + kNodeFlagsOffset);
  s.split_count = get_le32(p + kNodeSplitCountOffset);
  for (std::size_t i = 0; i < 4; ++i) s.occupancy[i] = get_le64(p + kNodeOccupancyOffset + 8 * i);
  return s;
}

namespace {

// Appends `values` in 1 or 2 bytes each; refuses values that do not fit.
uint8_t* put_values(uint8_t* out, const std::vector<uint16_t>& values, int value_bits,
                    const char* what) {
  if (value_bytes(value_bits) == 1) {
    for (uint16_t v : values) {
      if (v > 0xFF) {
        throw FormatError(
            fmt::format("{} value {} does not fit the database's 8-bit values", what, v));
      }
      *out++ = uint8_t(v);
    }
  } else {
    for (uint16_t v : values) {
      put_le16(out, v);
      out += 2;
    }
  }
  return out;
}

const uint8_t* get_values(const uint8_t* in, std::vector<uint16_t>& values, int value_bits) {
  if (value_bytes(value_bits) == 1) {
    for (auto& v : values) v = *in++;
  } else {
    for (auto& v : values) {
      v = get_le16(in);
      in += 2;
    }
  }
  return in;
}

void check_size(std::span<const uint8_t> payload, std::size_t expected, const char* kind, int size,
                int value_bits) {
  if (payload.size() != expected) {
    throw FormatError(
        fmt::format("{} payload is {} bytes, a {}³ brick of {}-bit values is {} bytes", kind,
                    payload.size(), size, value_bits, expected));
  }
}

}  // namespace

std::vector<uint8_t> encode_split_brick_payload(const SplitBrick& brick, int value_bits) {
  const std::size_t n =
      std::size_t(brick.size()) * std::size_t(brick.size()) * std::size_t(brick.size());
  if (brick.plane_codes().size() != n || brick.front().size() != n || brick.back().size() != n) {
    throw FormatError(fmt::format(
        "split brick of size {} holds {} plane codes, {} fronts and {} backs (expected {} each)",
        brick.size(), brick.plane_codes().size(), brick.front().size(), brick.back().size(), n));
  }
  std::vector<uint8_t> out(split_brick_payload_size(std::size_t(brick.size()), value_bits));
  uint8_t* p = out.data();
  for (uint32_t code : brick.plane_codes()) {
    put_le32(p, code);
    p += kPlaneCodeBytes;
  }
  p = put_values(p, brick.front(), value_bits, "front");
  put_values(p, brick.back(), value_bits, "back");
  return out;
}

SplitBrick decode_split_brick_payload(std::span<const uint8_t> payload, int size, int value_bits) {
  check_size(payload, split_brick_payload_size(std::size_t(size), value_bits), "split brick", size,
             value_bits);
  SplitBrick brick(size);
  const uint8_t* p = payload.data();
  for (auto& code : brick.plane_codes()) {
    code = get_le32(p);
    p += kPlaneCodeBytes;
  }
  p = get_values(p, brick.front(), value_bits);
  get_values(p, brick.back(), value_bits);
  return brick;
}

std::vector<uint8_t> encode_grid_brick_payload(const GridBrick& brick, int value_bits) {
  const std::size_t n =
      std::size_t(brick.size()) * std::size_t(brick.size()) * std::size_t(brick.size());
  if (brick.values().size() != n) {
    throw FormatError(fmt::format("grid brick of size {} holds {} values (expected {})",
                                  brick.size(), brick.values().size(), n));
  }
  std::vector<uint8_t> out(grid_brick_payload_size(std::size_t(brick.size()), value_bits));
  put_values(out.data(), brick.values(), value_bits, "grid");
  return out;
}

GridBrick decode_grid_brick_payload(std::span<const uint8_t> payload, int size, int value_bits) {
  check_size(payload, grid_brick_payload_size(std::size_t(size), value_bits), "grid brick", size,
             value_bits);
  GridBrick brick(size);
  get_values(payload.data(), brick.values(), value_bits);
  return brick;
}

DatabaseHeader read_header_record(std::span<const uint8_t> record) {
  const DatabaseHeader header = decode_header_payload(decode_record(record, kHeaderMagic));
  switch (header.format_major) {
    case format_major(kFormatV1_0):
      break;
    default:
      throw FormatError(
          fmt::format("unknown format major version {}.{} (this svx reads major version {})",
                      header.format_major, header.format_minor, format_major(kFormatCurrent)));
  }
  const RecordHeader framing = parse_record_header(record);
  if (framing.major != header.format_major || framing.minor != header.format_minor) {
    throw FormatError(fmt::format("header payload says format {}.{}, its record header {}.{}",
                                  header.format_major, header.format_minor, framing.major,
                                  framing.minor));
  }
  if (auto problem = header_problem(header)) throw FormatError(*problem);
  return header;
}

NodeSummary read_node_record(std::span<const uint8_t> record) {
  return decode_node_payload(decode_record(record, kNodeMagic));
}

SplitBrick read_split_brick_record(std::span<const uint8_t> record, const DatabaseHeader& header) {
  return decode_split_brick_payload(decode_record(record, kBrickMagic), header.brick_size,
                                    header.value_bits);
}

GridBrick read_grid_brick_record(std::span<const uint8_t> record, const DatabaseHeader& header) {
  return decode_grid_brick_payload(decode_record(record, kBrickMagic), header.brick_size,
                                   header.value_bits);
}

nlohmann::json read_metadata_record(std::span<const uint8_t> record) {
  const std::vector<uint8_t> text = decode_record(record, kMetadataMagic);
  try {
    return nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(fmt::format("metadata is not valid JSON: {}", e.what()));
  }
}

}  // namespace svx::dbformat
