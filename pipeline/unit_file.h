#pragma once
// A committed work unit (partition/build_plan.h): the brick and node-summary records of one row
// of nodes, exactly as the database will store them, plus the unit's share of the value
// histogram. These bytes are the payload of the unit's record in its rank's segment of the work
// directory (pipeline/work_directory.h), which is the build's checkpoint: a record counts only
// when complete and intact, so a crash redoes only the units that were in flight. Layout
// (little-endian), docs/FORMAT.md §11:
//
//   "SVXU"  u16 version (2)  u16 reserved
//   i32 depth  i64 z  i64 y  i64 x_begin  i64 x_end
//   u32 record count  u32 histogram bins (0 or 256)  bins × u64
//   u32 label count L (label builds' leaf units, else 0)  L × (u16 sample value, u64 voxels)
//   records: u8 kind (1 brick, 2 node)  u8 depth  u32 x  u32 y  u32 z  u32 length  bytes
//   u32 CRC-32 of everything before it

#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/node_key.h"
#include "db/record_bytes.h"
#include "partition/build_plan.h"

namespace svx {

// Version 2 appended the label counts. A build's fingerprint (build_fingerprint) names it, so
// checkpoints of another version are a different build (--restart), never half-read.
inline constexpr uint16_t kUnitFileVersion = 2;

struct UnitRecord {
  NodeKey key;
  RecordKind kind = RecordKind::kNode;
  std::vector<uint8_t> bytes;
};

struct UnitFile {
  WorkUnit unit;
  std::vector<UnitRecord> records;  // per node in x order: its brick (if stored), then its summary
  std::vector<uint64_t> histogram;  // leaf units: 256 bins over the unit's own voxels
  // Leaf units of label builds: every sample value among the unit's own voxels with its voxel
  // count, ascending by value (the exact label set; the histogram's 16-bit bins are coarse).
  std::vector<std::pair<uint16_t, uint64_t>> label_counts;
};

std::vector<uint8_t> serialize_unit(const UnitFile& unit);
// Whether parse_unit computes the unit's trailer CRC: kAlreadyVerified where the caller has just
// checked a CRC over exactly these bytes (a work-directory segment record's payload CRC covers
// the whole unit file, trailer included), so the bytes are what serialize_unit wrote.
enum class UnitCrc { kVerify, kAlreadyVerified };
// FormatError naming `path` when the bytes are not a complete, intact unit file.
UnitFile parse_unit(std::span<const uint8_t> bytes, const std::string& path,
                    UnitCrc crc = UnitCrc::kVerify);

}  // namespace svx
