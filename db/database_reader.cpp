#include "db/database_reader.h"

#include <fmt/format.h>

#include <cstring>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "db/database_bdb.h"
#include "db/database_format.h"
#include "db/database_payload.h"
#include "db/record_codec.h"

namespace svx {

using namespace dbformat;

namespace {

std::span<const uint8_t> bytes_of(std::string_view text) {
  return {reinterpret_cast<const uint8_t*>(text.data()), text.size()};
}

}  // namespace

struct DatabaseReader::Impl {
  std::filesystem::path path;
  std::string path_text;
  DatabaseHeader header;
  std::unique_ptr<BdbFile> db;

  std::optional<BdbBuffer> get_node_record(uint8_t tag, const NodeKey& key) const {
    if (!in_octree(key, header.depth_count))
      return std::nullopt;  // also keeps depth within the key's u8
    return db->get(encode_node_key(tag, key));
  }

  void check_reconstruction(bool split) const {
    if ((header.reconstruction == Reconstruction::kSplit) != split) {
      throw FormatError(describe(
          path_text,
          fmt::format("asked for {} bricks, but the database holds '{}' bricks",
                      split ? "split" : "grid", reconstruction_name(header.reconstruction))));
    }
  }

  // Checks one record as scan() does; throws FormatError naming file and record.
  void check_record(std::span<const uint8_t> key, std::span<const uint8_t> value,
                    DatabaseStats& stats) const {
    const auto parsed = parse_key(key);
    if (!parsed) throw FormatError(describe(path_text, describe_key(key) + ": unknown record key"));
    const std::string name = describe_record(parsed->type, parsed->node);
    with_record_context(path_text, name, [&] {
      // Records are counted by key, sound or not; the problems say which are bad.
      const uint32_t depth = parsed->node.depth;
      if (parsed->type == RecordType::kBrick) {
        ++stats.brick_records;
        if (depth < stats.bricks_per_depth.size()) ++stats.bricks_per_depth[depth];
      } else if (parsed->type == RecordType::kNode) {
        ++stats.node_records;
        if (depth < stats.nodes_per_depth.size()) ++stats.nodes_per_depth[depth];
      }
      if (parsed->type == RecordType::kBrick || parsed->type == RecordType::kNode) {
        if (!in_octree(parsed->node, header.depth_count)) {
          throw FormatError(fmt::format("key outside the octree of {} levels", header.depth_count));
        }
      }
      switch (parsed->type) {
        case RecordType::kBrick: {
          const auto payload = decode_record(value, kBrickMagic);
          stats.uncompressed_bytes += payload.size();
          if (header.reconstruction == Reconstruction::kSplit) {
            decode_split_brick_payload(payload, header.brick_size, header.value_bits);
          } else {
            decode_grid_brick_payload(payload, header.brick_size, header.value_bits);
          }
          break;
        }
        case RecordType::kNode:
          read_node_record(value);
          break;
        case RecordType::kHeader:
          read_header_record(value);
          break;
        case RecordType::kMetadata:
          read_metadata_record(value);
          break;
      }
    });
  }
};

DatabaseReader::DatabaseReader(const std::filesystem::path& path)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->path_text = path.string();
  impl_->db = std::make_unique<BdbFile>(path, BdbFile::Mode::kReadOnly);
  const auto record = impl_->db->get(bytes_of(kHeaderKey));
  if (!record) {
    throw FormatError(describe(impl_->path_text,
                               "not a complete svx database: it has no header record (the "
                               "writer stores it last, at commit)"));
  }
  impl_->header = with_record_context(impl_->path_text, "header record",
                                      [&] { return read_header_record(record->bytes()); });
}

DatabaseReader::~DatabaseReader() = default;

const DatabaseHeader& DatabaseReader::header() const {
  return impl_->header;
}
const std::filesystem::path& DatabaseReader::path() const {
  return impl_->path;
}

std::optional<SplitBrick> DatabaseReader::split_brick(const NodeKey& key) const {
  impl_->check_reconstruction(true);
  const auto record = impl_->get_node_record(kBrickTag, key);
  if (!record) return std::nullopt;
  return with_record_context(impl_->path_text, describe_record(RecordType::kBrick, key), [&] {
    return read_split_brick_record(record->bytes(), impl_->header);
  });
}

std::optional<GridBrick> DatabaseReader::grid_brick(const NodeKey& key) const {
  impl_->check_reconstruction(false);
  const auto record = impl_->get_node_record(kBrickTag, key);
  if (!record) return std::nullopt;
  return with_record_context(impl_->path_text, describe_record(RecordType::kBrick, key), [&] {
    return read_grid_brick_record(record->bytes(), impl_->header);
  });
}

std::optional<NodeSummary> DatabaseReader::node(const NodeKey& key) const {
  const auto record = impl_->get_node_record(kNodeTag, key);
  if (!record) return std::nullopt;
  return with_record_context(impl_->path_text, describe_record(RecordType::kNode, key),
                             [&] { return read_node_record(record->bytes()); });
}

void DatabaseReader::for_each_node(
    const std::function<void(const NodeKey&, const NodeSummary&)>& visit) const {
  visit_nodes([&](const NodeKey& key, const NodeSummary& summary) {
    visit(key, summary);
    return true;
  });
}

void DatabaseReader::visit_nodes(
    const std::function<bool(const NodeKey&, const NodeSummary&)>& visit) const {
  const uint8_t start[1] = {kNodeTag};
  impl_->db->visit_from(start, [&](std::span<const uint8_t> key, std::span<const uint8_t> value) {
    if (key.empty() || key[0] != kNodeTag) return false;  // past the 'N' range
    const auto parsed = parse_key(key);
    if (!parsed) {
      throw FormatError(describe(impl_->path_text, describe_key(key) + ": unknown record key"));
    }
    const NodeSummary summary =
        with_record_context(impl_->path_text, describe_record(RecordType::kNode, parsed->node),
                            [&] { return read_node_record(value); });
    return visit(parsed->node, summary);
  });
}

nlohmann::json DatabaseReader::metadata() const {
  const auto record = impl_->db->get(bytes_of(kMetadataKey));
  if (!record) return nlohmann::json::object();  // optional record: absent means "nothing known"
  return with_record_context(impl_->path_text, "metadata record",
                             [&] { return read_metadata_record(record->bytes()); });
}

void DatabaseReader::for_each_record(const RecordVisitor& visit) const {
  impl_->db->visit_from({}, visit);
}

DatabaseStats DatabaseReader::scan() const {
  DatabaseStats stats;
  stats.bricks_per_depth.assign(impl_->header.depth_count, 0);
  stats.nodes_per_depth.assign(impl_->header.depth_count, 0);
  try {
    impl_->db->visit_from({}, [&](std::span<const uint8_t> key, std::span<const uint8_t> value) {
      stats.stored_bytes += value.size();
      if (key.size() != 7 || std::memcmp(key.data(), "Hheader", 7) != 0) {
        stats.content_crc = dbformat::crc32_of(key, stats.content_crc);
        stats.content_crc = dbformat::crc32_of(value, stats.content_crc);
      }
      try {
        impl_->check_record(key, value, stats);
      } catch (const FormatError& e) {
        stats.problems.emplace_back(e.what());
      }
      return true;
    });
  } catch (const Error& e) {
    // The btree itself is damaged (or the disk fails): report how far the walk got.
    stats.problems.push_back(fmt::format("cannot walk all records: {}", e.what()));
  }
  return stats;
}

}  // namespace svx
