#include "io/metaimage_reader.h"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <optional>
#include <vector>

#include "core/error.h"
#include "io/byte_source.h"
#include "io/dense_volume_reader.h"
#include "io/header_text.h"
#include "io/inflate_index.h"
#include "io/volume_limits.h"

namespace svx {
namespace {

using namespace header_text;

constexpr uint64_t kMaxHeaderBytes = 1ull << 20;

struct MetaHeader {
  std::map<std::string, std::string> fields;  // lower-cased key -> trimmed value
  uint64_t end = 0;                           // first byte after the ElementDataFile line
};

MetaHeader read_header(const FileByteSource& file) {
  const std::string& path = file.path();
  const std::size_t n = static_cast<std::size_t>(std::min(file.size(), kMaxHeaderBytes));
  std::string text(n, '\0');
  file.read_at(0, std::as_writable_bytes(std::span(text.data(), n)));
  MetaHeader header;
  std::size_t pos = 0;
  uint64_t line_number = 0;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) {
      if (text.size() == kMaxHeaderBytes) {
        throw InputError(describe(path, "no ElementDataFile line within the first 1 MiB"));
      }
      eol = text.size();
    }
    const std::string_view line = trim(std::string_view(text).substr(pos, eol - pos));
    const uint64_t line_offset = pos;
    pos = std::min(eol + 1, text.size());
    ++line_number;
    if (line.empty() || line.front() == '#') continue;
    const std::size_t eq = line.find('=');
    if (eq == std::string_view::npos) {
      throw InputError(describe_at(
          path, line_offset,
          fmt::format("line {}: expected 'Key = Value', found '{}'", line_number, line)));
    }
    const std::string key = lower(trim(line.substr(0, eq)));
    header.fields[key] = std::string(trim(line.substr(eq + 1)));
    if (key == "elementdatafile") {
      // MetaIO ends the header here; for LOCAL data the voxels follow this line.
      header.end = pos;
      return header;
    }
  }
  throw InputError(describe(path, "missing required field 'ElementDataFile'"));
}

bool parse_bool(const std::string& value, const std::string& path, const char* key) {
  const std::string v = lower(value);
  if (v == "true" || v == "1") return true;
  if (v == "false" || v == "0") return false;
  throw InputError(describe(path, fmt::format("{} = '{}': expected True or False", key, value)));
}

}  // namespace

std::unique_ptr<VolumeReader> open_metaimage_volume(const std::string& path) {
  auto header_file = std::make_shared<FileByteSource>(path);
  const MetaHeader header = read_header(*header_file);
  const HeaderFields fields(header.fields, path);
  auto field = [&](const char* key) { return fields.find(key); };
  auto required = [&](const char* key) { return fields.required(key); };

  const int64_t ndims = parse_int(required("NDims"), path, "NDims");
  if (ndims != 3) {
    throw InputError(
        describe(path, fmt::format("NDims = {}: only 3-D volumes are supported", ndims)));
  }
  if (auto channels = field("ElementNumberOfChannels")) {
    if (parse_int(*channels, path, "ElementNumberOfChannels") != 1) {
      throw InputError(describe(path, "ElementNumberOfChannels must be 1 (scalar volumes only)"));
    }
  }
  if (auto binary = field("BinaryData"); binary && !parse_bool(*binary, path, "BinaryData")) {
    throw InputError(describe(path, "BinaryData = False (ASCII voxel data) is not supported"));
  }

  VolumeInfo info;
  info.path = path;
  info.format = "metaimage";
  const auto dims = parse_ints(required("DimSize"), 3, path, "DimSize");
  info.dims = {dims[0], dims[1], dims[2]};
  const std::string type = required("ElementType");
  if (type == "MET_UCHAR") {
    info.type = VoxelType::kU8;
  } else if (type == "MET_USHORT") {
    info.type = VoxelType::kU16;
  } else if (type == "MET_SHORT") {
    info.type = VoxelType::kI16;
  } else if (type == "MET_FLOAT") {
    info.type = VoxelType::kF32;
  } else {
    throw InputError(describe(path, fmt::format("ElementType {} is not supported (supported: "
                                                "MET_UCHAR, MET_USHORT, MET_SHORT, MET_FLOAT)",
                                                type)));
  }
  std::optional<std::string> spacing = field("ElementSpacing");
  if (!spacing) spacing = field("ElementSize");
  if (spacing) {
    const auto v = parse_doubles(*spacing, 3, path, "ElementSpacing");
    info.spacing = checked_spacing(path, "ElementSpacing", {v[0], v[1], v[2]}, info.warnings);
  }
  const uint64_t data_bytes = checked_volume_bytes(describe(path, "DimSize"), info.dims, info.type);
  std::optional<std::string> msb = field("BinaryDataByteOrderMSB");
  if (!msb) msb = field("ElementByteOrderMSB");
  if (!msb) msb = field("ByteOrderMSB");
  if (msb) {
    info.byte_order =
        parse_bool(*msb, path, "BinaryDataByteOrderMSB") ? ByteOrder::kBig : ByteOrder::kLittle;
  }
  const bool compressed = field("CompressedData")
                              ? parse_bool(*field("CompressedData"), path, "CompressedData")
                              : false;
  info.compressed = compressed;
  const int64_t header_size =
      field("HeaderSize") ? parse_int(*field("HeaderSize"), path, "HeaderSize") : 0;
  if (header_size < -1) throw InputError(describe(path, "HeaderSize must be -1 or more"));

  const std::string data_name = required("ElementDataFile");
  std::shared_ptr<FileByteSource> data_file = header_file;
  uint64_t base = header.end;
  if (data_name != "LOCAL") {
    if (data_name == "LIST" || words(data_name).size() != 1) {
      throw InputError(describe(path, fmt::format("ElementDataFile = {}: multi-file data are not "
                                                  "supported",
                                                  data_name)));
    }
    const std::string data_path = relative_to_header(path, data_name);
    try {
      data_file = std::make_shared<FileByteSource>(data_path);
    } catch (const IoError& e) {
      // Name the header too: the user opened it, not the data file.
      throw InputError(describe(path, fmt::format("ElementDataFile: {}", e.what())));
    }
    base = 0;
  }
  info.data_files = {data_file->path()};

  if (compressed) {
    if (header_size == -1) {
      throw InputError(describe(path, "HeaderSize = -1 is not supported with compressed data"));
    }
    InflateIndexOptions options;
    options.size_hint = data_bytes;
    auto source =
        std::make_shared<InflateIndex>(data_file->path(), base + static_cast<uint64_t>(header_size),
                                       InflateIndex::kToEndOfFile, options);
    return std::make_unique<DenseVolumeReader>(std::move(info), std::move(source), 0);
  }
  uint64_t offset = base + static_cast<uint64_t>(std::max<int64_t>(header_size, 0));
  if (header_size == -1) {
    offset = data_file->size() >= data_bytes ? data_file->size() - data_bytes : 0;
  }
  // DenseVolumeReader checks that the file holds the voxel data from `offset`.
  return std::make_unique<DenseVolumeReader>(std::move(info), std::move(data_file), offset);
}

}  // namespace svx
