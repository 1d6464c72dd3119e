#include "db/database_format.h"

#include <fmt/format.h>

#include <algorithm>

namespace svx::dbformat {

NodeKeyBytes encode_node_key(uint8_t tag, const NodeKey& key) {
  NodeKeyBytes bytes{};
  bytes[0] = tag;
  bytes[kKeyDepthOffset] = uint8_t(key.depth);  // callers check depth < kMaxDepthCount
  put_be32(bytes.data() + kKeyZOffset, key.z);
  put_be32(bytes.data() + kKeyYOffset, key.y);
  put_be32(bytes.data() + kKeyXOffset, key.x);
  return bytes;
}

namespace {

bool equals(std::span<const uint8_t> key, std::string_view expected) {
  return key.size() == expected.size() &&
         std::equal(key.begin(), key.end(), expected.begin(),
                    [](uint8_t a, char b) { return a == uint8_t(b); });
}

}  // namespace

std::optional<ParsedKey> parse_key(std::span<const uint8_t> key) {
  if (key.empty()) return std::nullopt;
  if ((key[0] == kBrickTag || key[0] == kNodeTag) && key.size() == kNodeKeySize) {
    NodeKey node;
    node.depth = key[kKeyDepthOffset];
    node.z = get_be32(key.data() + kKeyZOffset);
    node.y = get_be32(key.data() + kKeyYOffset);
    node.x = get_be32(key.data() + kKeyXOffset);
    return ParsedKey{key[0] == kBrickTag ? RecordType::kBrick : RecordType::kNode, node};
  }
  if (equals(key, kHeaderKey)) return ParsedKey{RecordType::kHeader, {}};
  if (equals(key, kMetadataKey)) return ParsedKey{RecordType::kMetadata, {}};
  return std::nullopt;
}

std::string describe_record(RecordType type, const NodeKey& node) {
  switch (type) {
    case RecordType::kBrick:
      return "brick " + to_string(node);
    case RecordType::kNode:
      return "node " + to_string(node);
    case RecordType::kHeader:
      return "header record";
    case RecordType::kMetadata:
      return "metadata record";
  }
  return "record";
}

std::string describe_key(std::span<const uint8_t> key) {
  if (auto parsed = parse_key(key)) return describe_record(parsed->type, parsed->node);
  std::string hex;
  for (std::size_t i = 0; i < key.size() && i < 32; ++i) hex += fmt::format("{:02x}", key[i]);
  if (key.size() > 32) hex += "…";
  return fmt::format("unknown key 0x{} ({} bytes)", hex, key.size());
}

}  // namespace svx::dbformat
