// Database records: the header, node summary, split and grid brick and metadata decoders, on
// the bytes as they are and resealed (a valid CRC, so the payload decoders past it are reached).
// The first byte picks the brick size and value width of the database header bricks decode under.
#include <nlohmann/json.hpp>
#include <vector>

#include "db/database_header.h"
#include "db/database_payload.h"
#include "db/record_codec.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  svx::DatabaseHeader header;
  header.brick_size = static_cast<uint16_t>(1 + (data[0] & 15));
  header.value_bits = (data[0] & 16) ? 16 : 8;
  header.block_width = 2;
  std::vector<uint8_t> record(data + 1, data + size);
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      if (record.size() < svx::dbformat::kRecordHeaderSize) break;
      svx::dbformat::reseal_record(record);
    }
    const std::span<const uint8_t> r(record);
    svx::fuzz::expect_clean([&] { svx::dbformat::read_header_record(r); });
    svx::fuzz::expect_clean([&] { svx::dbformat::read_node_record(r); });
    svx::fuzz::expect_clean([&] { svx::dbformat::read_split_brick_record(r, header); });
    svx::fuzz::expect_clean([&] { svx::dbformat::read_grid_brick_record(r, header); });
    svx::fuzz::expect_clean([&] { svx::dbformat::read_metadata_record(r); });
  }
  // The payload decoders on raw bytes too.
  const std::span<const uint8_t> payload(data + 1, size - 1);
  svx::fuzz::expect_clean([&] { svx::dbformat::decode_node_payload(payload); });
  svx::fuzz::expect_clean([&] { svx::dbformat::decode_header_payload(payload); });
  svx::fuzz::expect_clean([&] {
    svx::dbformat::decode_split_brick_payload(payload, header.brick_size, header.value_bits);
  });
  svx::fuzz::expect_clean([&] {
    svx::dbformat::decode_grid_brick_payload(payload, header.brick_size, header.value_bits);
  });
  return 0;
}
