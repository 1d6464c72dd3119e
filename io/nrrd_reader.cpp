#include "io/nrrd_reader.h"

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

constexpr uint64_t kMaxHeaderBytes = 16ull << 20;

struct NrrdHeader {
  std::map<std::string, std::string> fields;  // lower-cased field name -> trimmed value
  bool has_blank_line = false;
  uint64_t data_start = 0;  // attached data: first byte after the blank line
};

// Reads the header: lines up to the first empty line (attached data follow it) or the end of
// the file (detached header).
NrrdHeader read_header(const FileByteSource& file) {
  const std::string& path = file.path();
  std::string text;
  NrrdHeader header;
  std::size_t line_start = 0;
  uint64_t line_number = 0;
  bool done = false;
  while (!done) {
    // Pull in more text until a complete line is available.
    std::size_t eol = text.find('\n', line_start);
    if (eol == std::string::npos) {
      if (text.size() >= file.size()) {
        if (line_start >= text.size()) break;
        eol = text.size();  // last line without a newline
      } else {
        if (text.size() >= kMaxHeaderBytes) {
          throw InputError(describe(path, fmt::format("no end of the NRRD header (a blank line) "
                                                      "within the first {} bytes",
                                                      kMaxHeaderBytes)));
        }
        const uint64_t n = std::min<uint64_t>(64 * 1024, file.size() - text.size());
        const std::size_t old = text.size();
        text.resize(old + n);
        file.read_at(old, std::as_writable_bytes(std::span(text.data() + old, n)));
        continue;
      }
    }
    std::string_view line(text.data() + line_start, eol - line_start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    ++line_number;
    const uint64_t line_offset = line_start;
    line_start = std::min(eol + 1, text.size());
    if (line_number == 1) {
      if (line.substr(0, 4) != "NRRD") {
        throw InputError(describe_at(path, 0,
                                     "expected the NRRD magic 'NRRD000X' on the first "
                                     "line"));
      }
      continue;
    }
    if (line.empty()) {
      header.has_blank_line = true;
      header.data_start = line_start;
      done = true;
      continue;
    }
    if (line.front() == '#') continue;
    if (line.find(":=") != std::string_view::npos) continue;  // key/value pairs: not ours
    const std::size_t colon = line.find(": ");
    if (colon == std::string_view::npos) {
      throw InputError(describe_at(
          path, line_offset,
          fmt::format("line {}: expected 'field: value', found '{}'", line_number, line)));
    }
    const std::string field = lower(trim(line.substr(0, colon)));
    header.fields[field] = std::string(trim(line.substr(colon + 2)));
    if (line_start >= text.size() && text.size() >= file.size()) done = true;
  }
  return header;
}

VoxelType parse_type(const std::string& value, const std::string& path) {
  // Normalise spacing so "unsigned  char" and "unsigned char" compare alike.
  const std::string lowered = lower(value);  // outlives the views words() returns
  std::string t;
  for (auto w : words(lowered)) {
    if (!t.empty()) t += ' ';
    t += w;
  }
  if (t == "uchar" || t == "unsigned char" || t == "uint8" || t == "uint8_t") {
    return VoxelType::kU8;
  }
  if (t == "ushort" || t == "unsigned short" || t == "unsigned short int" || t == "uint16" ||
      t == "uint16_t") {
    return VoxelType::kU16;
  }
  if (t == "short" || t == "short int" || t == "signed short" || t == "signed short int" ||
      t == "int16" || t == "int16_t") {
    return VoxelType::kI16;
  }
  if (t == "float") return VoxelType::kF32;
  throw InputError(describe(path, fmt::format("NRRD type '{}' is not supported (supported: uchar, "
                                              "ushort, short, float and their aliases)",
                                              value)));
}

std::array<double, 3> parse_space_directions(const std::string& value, const std::string& path) {
  // "(1,0,0) (0,1,0) (0,0,1.5)": one vector per axis; the spacing is its length.
  std::array<double, 3> spacing{1.0, 1.0, 1.0};
  const auto vectors = words(value);
  if (vectors.size() != 3) {
    throw InputError(describe(path, fmt::format("field 'space directions': expected 3 vectors, "
                                                "found '{}'",
                                                value)));
  }
  for (std::size_t axis = 0; axis < 3; ++axis) {
    std::string_view v = vectors[axis];
    if (v == "none") continue;
    if (v.size() < 2 || v.front() != '(' || v.back() != ')') {
      throw InputError(describe(path, fmt::format("field 'space directions': '{}' is not a "
                                                  "vector '(a,b,c)'",
                                                  v)));
    }
    v = v.substr(1, v.size() - 2);
    double sum = 0;
    std::size_t start = 0;
    while (start <= v.size()) {
      const std::size_t comma = std::min(v.find(',', start), v.size());
      const double c = parse_double(trim(v.substr(start, comma - start)), path, "space directions");
      sum += c * c;
      start = comma + 1;
    }
    spacing[axis] = std::sqrt(sum);
  }
  return spacing;
}

// Offset of the byte after the first `lines` newlines at or after `start`.
uint64_t skip_lines(const FileByteSource& file, uint64_t start, int64_t lines) {
  uint64_t pos = start;
  std::vector<std::byte> buf(64 * 1024);
  while (lines > 0) {
    if (pos >= file.size()) {
      throw InputError(describe_at(file.path(), pos, "file ends inside the lines of 'line skip'"));
    }
    const std::size_t n =
        static_cast<std::size_t>(std::min<uint64_t>(buf.size(), file.size() - pos));
    file.read_at(pos, std::span(buf.data(), n));
    std::size_t i = 0;
    for (; i < n && lines > 0; ++i) {
      if (buf[i] == std::byte{'\n'}) --lines;
    }
    pos += i;
  }
  return pos;
}

}  // namespace

std::unique_ptr<VolumeReader> open_nrrd_volume(const std::string& path) {
  auto header_file = std::make_shared<FileByteSource>(path);
  const NrrdHeader header = read_header(*header_file);
  const HeaderFields fields(header.fields, path);
  auto field = [&](const char* name) { return fields.find(name); };
  auto required = [&](const char* name) { return fields.required(name); };

  const int64_t dimension = parse_int(required("dimension"), path, "dimension");
  if (dimension != 3) {
    throw InputError(
        describe(path, fmt::format("dimension is {}, only 3-D volumes are supported", dimension)));
  }
  VolumeInfo info;
  info.path = path;
  info.format = "nrrd";
  info.type = parse_type(required("type"), path);
  const auto sizes = parse_ints(required("sizes"), 3, path, "sizes");
  info.dims = {sizes[0], sizes[1], sizes[2]};
  const uint64_t data_bytes =
      checked_volume_bytes(describe(path, "field 'sizes'"), info.dims, info.type);

  const std::string encoding = lower(required("encoding"));
  bool gzip = false;
  if (encoding == "gzip" || encoding == "gz") {
    gzip = true;
  } else if (encoding != "raw") {
    throw InputError(describe(path, fmt::format("encoding '{}' is not supported (supported: raw, "
                                                "gzip)",
                                                encoding)));
  }
  info.compressed = gzip;

  if (voxel_type_size(info.type) > 1) {
    const auto endian = field("endian");
    if (!endian) {
      throw InputError(describe(path, "missing field 'endian' (required for multi-byte types)"));
    }
    const std::string e = lower(*endian);
    if (e == "little") {
      info.byte_order = ByteOrder::kLittle;
    } else if (e == "big") {
      info.byte_order = ByteOrder::kBig;
    } else {
      throw InputError(describe(path, fmt::format("endian '{}' must be little or big", *endian)));
    }
  }

  if (auto s = field("spacings")) {
    const auto v = parse_doubles(*s, 3, path, "spacings");
    for (int i = 0; i < 3; ++i) info.spacing[i] = v[i];
  } else if (auto d = field("space directions")) {
    info.spacing = parse_space_directions(*d, path);
  }
  // NRRD writes "nan" for an unknown spacing: unit spacing, with a warning.
  info.spacing = checked_spacing(path, "spacings", info.spacing, info.warnings,
                                 /*nan_means_unknown=*/true);

  // Where the data are: this file after the header, or a detached data file.
  std::shared_ptr<FileByteSource> data_file = header_file;
  uint64_t base = header.data_start;
  std::optional<std::string> data_name = field("data file");
  if (!data_name) data_name = field("datafile");
  if (data_name && *data_name != "LOCAL") {
    if (words(*data_name).size() != 1 || data_name->substr(0, 4) == "LIST") {
      throw InputError(describe(path, fmt::format("'data file: {}': multi-file data are not "
                                                  "supported",
                                                  *data_name)));
    }
    try {
      data_file = std::make_shared<FileByteSource>(relative_to_header(path, *data_name));
    } catch (const IoError& e) {
      // Name the header too: the user opened it, not the data file.
      throw InputError(describe(path, fmt::format("data file: {}", e.what())));
    }
    base = 0;
  } else if (!header.has_blank_line) {
    throw InputError(describe(path,
                              "no 'data file' field and no data after the header (expected "
                              "a blank line, then the data)"));
  }
  const int64_t line_skip =
      field("line skip") ? parse_int(*field("line skip"), path, "line skip") : 0;
  const int64_t byte_skip =
      field("byte skip") ? parse_int(*field("byte skip"), path, "byte skip") : 0;
  if (line_skip < 0) throw InputError(describe(path, "'line skip' must not be negative"));
  if (byte_skip < -1) throw InputError(describe(path, "'byte skip' must be -1 or more"));
  info.data_files = {data_file->path()};
  base = skip_lines(*data_file, base, line_skip);

  if (gzip) {
    if (byte_skip == -1) {
      throw InputError(describe(path, "'byte skip: -1' is not supported with gzip encoding"));
    }
    InflateIndexOptions options;
    options.size_hint = data_bytes + static_cast<uint64_t>(byte_skip);
    auto source = std::make_shared<InflateIndex>(data_file->path(), base,
                                                 InflateIndex::kToEndOfFile, options);
    return std::make_unique<DenseVolumeReader>(std::move(info), std::move(source),
                                               static_cast<uint64_t>(byte_skip));
  }
  uint64_t offset = base + static_cast<uint64_t>(std::max<int64_t>(byte_skip, 0));
  if (byte_skip == -1) {
    if (data_file->size() < data_bytes) {
      throw InputError(describe(data_file->path(),
                                fmt::format("file has {} bytes, expected at least {} bytes of "
                                            "voxel data",
                                            data_file->size(), data_bytes)));
    }
    offset = data_file->size() - data_bytes;
  }
  // DenseVolumeReader checks that the file holds the voxel data from `offset`.
  return std::make_unique<DenseVolumeReader>(std::move(info), std::move(data_file), offset);
}

}  // namespace svx
