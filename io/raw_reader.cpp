#include "io/raw_reader.h"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <filesystem>

#include "core/error.h"
#include "io/byte_source.h"
#include "io/dense_volume_reader.h"
#include "io/volume_limits.h"

namespace svx {
namespace {

struct RawLayout {
  Index3 dims;
  VoxelType type = VoxelType::kU8;
  ByteOrder byte_order = ByteOrder::kLittle;
  uint64_t header_bytes = 0;
  std::array<double, 3> spacing{1.0, 1.0, 1.0};
};

template <typename T>
std::array<T, 3> toml_triple(const std::string& sidecar, const toml::table& table,
                             const char* key) {
  const toml::array* arr = table[key].as_array();
  if (!arr || arr->size() != 3) {
    throw InputError(describe(sidecar, fmt::format("'{}' must be an array of 3 numbers", key)));
  }
  std::array<T, 3> out{};
  for (std::size_t i = 0; i < 3; ++i) {
    // Integers from integer nodes only: toml++ converts a float node to an integer without a
    // range check (undefined behaviour for 1e300, found by fuzz/fuzz_raw).
    const std::optional<T> v =
        std::is_integral_v<T> && !(*arr)[i].is_integer() ? std::nullopt : (*arr)[i].value<T>();
    if (!v) {
      throw InputError(
          describe(sidecar, fmt::format("'{}' element {} is not a {}", key, i,
                                        std::is_integral_v<T> ? "integer" : "number")));
    }
    out[i] = *v;
  }
  return out;
}

RawLayout read_sidecar(const std::string& sidecar) {
  toml::table table;
  try {
    table = toml::parse_file(sidecar);
  } catch (const toml::parse_error& e) {
    throw InputError(describe(
        sidecar, fmt::format("line {}: invalid TOML: {}", e.source().begin.line, e.description())));
  }
  for (const auto& [key, value] : table) {
    const std::string_view k = key.str();
    if (k != "dims" && k != "type" && k != "byte_order" && k != "header_bytes" && k != "spacing") {
      throw InputError(describe(
          sidecar, fmt::format("unknown key '{}' (expected dims, type, byte_order, header_bytes, "
                               "spacing)",
                               k)));
    }
  }
  RawLayout layout;
  if (!table.contains("dims")) throw InputError(describe(sidecar, "missing 'dims = [x, y, z]'"));
  const auto dims = toml_triple<int64_t>(sidecar, table, "dims");
  layout.dims = {dims[0], dims[1], dims[2]};

  const std::optional<std::string> type = table["type"].value<std::string>();
  if (!type) {
    throw InputError(describe(sidecar, "missing 'type' (\"u8\", \"u16\", \"i16\" or \"f32\")"));
  }
  layout.type = parse_voxel_type(*type, describe(sidecar, "'type' ="));

  if (table.contains("byte_order")) {
    const std::optional<std::string> order = table["byte_order"].value<std::string>();
    if (!order) throw InputError(describe(sidecar, "'byte_order' must be \"little\" or \"big\""));
    layout.byte_order = parse_byte_order(*order, describe(sidecar, "'byte_order' ="));
  }
  if (table.contains("header_bytes")) {
    const std::optional<int64_t> h =
        table["header_bytes"].is_integer() ? table["header_bytes"].value<int64_t>() : std::nullopt;
    if (!h || *h < 0) {
      throw InputError(describe(sidecar, "header_bytes must be a non-negative integer"));
    }
    layout.header_bytes = static_cast<uint64_t>(*h);
  }
  if (table.contains("spacing")) layout.spacing = toml_triple<double>(sidecar, table, "spacing");
  return layout;
}

}  // namespace

std::string raw_sidecar_path(const std::string& raw_path) {
  return raw_path + ".toml";
}

std::unique_ptr<VolumeReader> open_raw_volume(const std::string& path,
                                              const VolumeOpenOptions& options) {
  const std::string sidecar = raw_sidecar_path(path);
  RawLayout layout;
  std::error_code ec;
  if (std::filesystem::exists(sidecar, ec)) {
    layout = read_sidecar(sidecar);
    if (options.dims && *options.dims != layout.dims) {
      throw InputError(describe(sidecar,
                                "dims disagree with the dimensions given on the "
                                "command line / in the options"));
    }
    if (options.type && *options.type != layout.type) {
      throw InputError(describe(sidecar, "type disagrees with the type given in the options"));
    }
  } else {
    if (!options.dims || !options.type) {
      throw InputError(describe(
          path, fmt::format("raw volume needs its dimensions and voxel type: give them in the "
                            "options or in a sidecar file {}",
                            sidecar)));
    }
    layout.dims = *options.dims;
    layout.type = *options.type;
    layout.byte_order = options.byte_order;
    layout.header_bytes = options.header_bytes;
    if (options.spacing) layout.spacing = *options.spacing;
  }
  const uint64_t data_bytes = checked_volume_bytes(path, layout.dims, layout.type);
  std::vector<std::string> warnings;
  layout.spacing = checked_spacing(path, "spacing", layout.spacing, warnings);

  auto source = std::make_shared<FileByteSource>(path);
  if (layout.header_bytes > ~uint64_t{0} - data_bytes) {
    throw InputError(describe(
        path, fmt::format("header_bytes {} is beyond any file size", layout.header_bytes)));
  }
  const uint64_t expected = layout.header_bytes + data_bytes;
  if (source->size() != expected) {
    throw InputError(describe(
        path, fmt::format("file has {} bytes, expected {} ({} header bytes + {}x{}x{} {} voxels)",
                          source->size(), expected, layout.header_bytes, layout.dims.x,
                          layout.dims.y, layout.dims.z, voxel_type_name(layout.type))));
  }

  VolumeInfo info;
  info.path = path;
  info.format = "raw";
  info.dims = layout.dims;
  info.type = layout.type;
  info.byte_order = layout.byte_order;
  info.spacing = layout.spacing;
  info.compressed = false;
  info.warnings = std::move(warnings);
  return std::make_unique<DenseVolumeReader>(std::move(info), std::move(source),
                                             layout.header_bytes);
}

}  // namespace svx
