#include "db/database_writer.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <system_error>

#include "core/durable_file.h"
#include "core/error.h"
#include "db/database_bdb.h"
#include "db/database_format.h"
#include "db/database_payload.h"
#include "db/record_bytes.h"
#include "db/record_codec.h"

namespace svx {

using namespace dbformat;

namespace {

std::filesystem::path partial_path(const std::filesystem::path& path) {
  std::filesystem::path partial = path;
  partial += ".partial";
  return partial;
}

bool name_taken(const std::filesystem::path& path) {
  std::error_code ec;
  // symlink_status: a dangling link named <path> still occupies the name.
  return std::filesystem::symlink_status(path, ec).type() !=
             std::filesystem::file_type::not_found &&
         !ec;
}

}  // namespace

struct DatabaseWriter::Impl {
  std::filesystem::path path;
  std::filesystem::path partial;
  bool overwrite = false;
  DatabaseHeader header;
  std::unique_ptr<BdbFile> db;
  bool committed = false;

  BdbFile& open_db() const {
    if (!db) {
      throw Error(describe(path.string(), committed ? "database already committed"
                                                    : "database writer is closed after an error"));
    }
    return *db;
  }

  // Keys are encoded in a u8 depth and u32 coordinates; a key outside the octree would alias
  // another or never be found by the reader.
  void check_key(const NodeKey& key, RecordType type) const {
    if (!in_octree(key, header.depth_count)) {
      throw FormatError(
          describe(path.string(), fmt::format("{} is outside the octree of {} levels",
                                              describe_record(type, key), header.depth_count)));
    }
  }

  void check_reconstruction(bool split, const NodeKey& key) const {
    if ((header.reconstruction == Reconstruction::kSplit) != split) {
      throw FormatError(
          describe(path.string(),
                   fmt::format("{}: a {} brick cannot be stored in a '{}' database",
                               describe_record(RecordType::kBrick, key), split ? "split" : "grid",
                               reconstruction_name(header.reconstruction))));
    }
  }

  void check_brick_size(int size, const NodeKey& key) const {
    if (size != header.brick_size) {
      throw FormatError(
          describe(path.string(),
                   fmt::format("{}: brick size {} differs from the header's {}",
                               describe_record(RecordType::kBrick, key), size, header.brick_size)));
    }
  }

  std::optional<BdbBuffer> get_brick_record(const NodeKey& key) const {
    BdbFile& file = open_db();
    if (key.depth >= header.depth_count) return std::nullopt;  // also keeps depth within a u8
    return file.get(encode_node_key(kBrickTag, key));
  }
};

DatabaseWriter::DatabaseWriter(const std::filesystem::path& path, const DatabaseHeader& header,
                               bool overwrite)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->partial = partial_path(path);
  impl_->overwrite = overwrite;
  impl_->header = header;
  impl_->header.format_major = format_major(kFormatCurrent);
  impl_->header.format_minor = format_minor(kFormatCurrent);
  if (auto problem = header_problem(impl_->header)) {
    throw FormatError(describe(path.string(), "cannot create a database: " + *problem));
  }
  if (!overwrite && name_taken(path)) {
    throw IoError(describe(path.string(), "database already exists (overwrite to replace it)"));
  }
  std::error_code ec;
  BdbFile::remove_file(impl_->partial, ec);  // stale file of a crashed run
  if (ec) {
    throw IoError(describe_errno(impl_->partial.string(), "cannot remove stale partial database",
                                 ec.value()));
  }
  impl_->db = std::make_unique<BdbFile>(impl_->partial, BdbFile::Mode::kCreate);
}

DatabaseWriter::~DatabaseWriter() {
  if (impl_ && !impl_->committed) {
    impl_->db.reset();  // closes, ignoring errors: we are discarding the file anyway
    std::error_code ec;
    BdbFile::remove_file(impl_->partial, ec);
  }
}

const DatabaseHeader& DatabaseWriter::header() const {
  return impl_->header;
}

void DatabaseWriter::put_split_brick(const NodeKey& key, const SplitBrick& brick) {
  impl_->check_key(key, RecordType::kBrick);
  impl_->check_reconstruction(true, key);
  impl_->check_brick_size(brick.size(), key);
  const auto record = with_record_context(
      impl_->path.string(), describe_record(RecordType::kBrick, key),
      [&] { return encode_split_brick_record(brick, impl_->header.value_bits); });
  impl_->open_db().put(encode_node_key(kBrickTag, key), record);
}

void DatabaseWriter::put_grid_brick(const NodeKey& key, const GridBrick& brick) {
  impl_->check_key(key, RecordType::kBrick);
  impl_->check_reconstruction(false, key);
  impl_->check_brick_size(brick.size(), key);
  const auto record = with_record_context(
      impl_->path.string(), describe_record(RecordType::kBrick, key),
      [&] { return encode_grid_brick_record(brick, impl_->header.value_bits); });
  impl_->open_db().put(encode_node_key(kBrickTag, key), record);
}

void DatabaseWriter::put_node(const NodeKey& key, const NodeSummary& summary) {
  impl_->check_key(key, RecordType::kNode);
  impl_->open_db().put(encode_node_key(kNodeTag, key), encode_node_record(summary));
}

DatabaseWriter::CheckedRecord DatabaseWriter::check_record(const NodeKey& key, RecordKind kind,
                                                           std::span<const uint8_t> record) const {
  const RecordType type = kind == RecordKind::kBrick ? RecordType::kBrick : RecordType::kNode;
  impl_->check_key(key, type);
  // Magic, version, sizes, CRC and codec, and the payload size this database's bricks or
  // summaries must have: a damaged checkpoint never lands (the CRC covers every stored byte).
  const uint32_t crc = with_record_context(impl_->path.string(), describe_record(type, key), [&] {
    const DatabaseHeader& h = impl_->header;
    const RecordHeader rh =
        dbformat::check_record(record, kind == RecordKind::kNode ? kNodeMagic : kBrickMagic);
    const std::size_t expected = kind == RecordKind::kNode ? kNodePayloadSize
                                 : h.reconstruction == Reconstruction::kSplit
                                     ? split_brick_payload_size(h.brick_size, h.value_bits)
                                     : grid_brick_payload_size(h.brick_size, h.value_bits);
    if (rh.raw_size != expected) {
      throw FormatError(fmt::format("payload of {} bytes, expected {}", rh.raw_size, expected));
    }
    return rh.crc;
  });
  return {key, kind, record, crc};
}

void DatabaseWriter::put_record(const CheckedRecord& r) {
  impl_->open_db().put(encode_node_key(r.kind == RecordKind::kBrick ? kBrickTag : kNodeTag, r.key),
                       r.bytes, r.crc);
}

void DatabaseWriter::put_record(const NodeKey& key, RecordKind kind,
                                std::span<const uint8_t> record) {
  put_record(check_record(key, kind, record));
}

void DatabaseWriter::put_metadata(const nlohmann::json& metadata) {
  std::string text;
  try {
    text = metadata.dump();
  } catch (const nlohmann::json::exception& e) {  // e.g. a string that is not UTF-8
    throw FormatError(describe(impl_->path.string(),
                               fmt::format("metadata record: cannot serialise: {}", e.what())));
  }
  const std::span<const uint8_t> bytes(reinterpret_cast<const uint8_t*>(text.data()), text.size());
  const auto record = encode_record(kMetadataMagic, bytes, Compression::kIfSmaller);
  const std::span<const uint8_t> key(reinterpret_cast<const uint8_t*>(kMetadataKey.data()),
                                     kMetadataKey.size());
  impl_->open_db().put(key, record);
}

std::optional<SplitBrick> DatabaseWriter::get_split_brick(const NodeKey& key) const {
  impl_->check_reconstruction(true, key);
  auto record = impl_->get_brick_record(key);
  if (!record) return std::nullopt;
  return with_record_context(
      impl_->partial.string(), describe_record(RecordType::kBrick, key),
      [&] { return read_split_brick_record(record->bytes(), impl_->header); });
}

std::optional<GridBrick> DatabaseWriter::get_grid_brick(const NodeKey& key) const {
  impl_->check_reconstruction(false, key);
  auto record = impl_->get_brick_record(key);
  if (!record) return std::nullopt;
  return with_record_context(
      impl_->partial.string(), describe_record(RecordType::kBrick, key),
      [&] { return read_grid_brick_record(record->bytes(), impl_->header); });
}

void DatabaseWriter::commit() {
  impl_->open_db();
  // Taken out of impl_: whatever happens below, the handle is not used again (a failed commit
  // leaves a writer whose destructor removes the partial file).
  std::unique_ptr<BdbFile> db = std::move(impl_->db);
  // Written last: a file with a header record was committed (docs/FORMAT.md §2).
  const auto record =
      encode_record(kHeaderMagic, encode_header_payload(impl_->header), Compression::kNever);
  const std::span<const uint8_t> key(reinterpret_cast<const uint8_t*>(kHeaderKey.data()),
                                     kHeaderKey.size());
  db->put(key, record);
  db->sync();
  db->close();  // flushes the cache; any write error (ENOSPC, EFBIG) surfaces by here
  db.reset();
  sync_file(impl_->partial);

  if (!impl_->overwrite && name_taken(impl_->path)) {
    throw IoError(describe(impl_->path.string(),
                           "database appeared while building (overwrite to replace it)"));
  }
  if (std::rename(impl_->partial.c_str(), impl_->path.c_str()) != 0) {
    throw IoError(describe_errno(impl_->path.string(),
                                 "cannot rename " + impl_->partial.string() + " to it", errno));
  }
  impl_->committed = true;  // from here on the destructor must not remove anything
  const auto parent = impl_->path.parent_path();
  sync_directory(parent);
}

}  // namespace svx
