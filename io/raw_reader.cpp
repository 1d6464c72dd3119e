#include "io/raw_reader.h"

#include <fmt/format.h>

#include <filesystem>
#include <limits>

#include "core/error.h"
#include "core/toml_fields.h"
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

RawLayout read_sidecar(const std::string& sidecar) {
  const TomlFields f{sidecar};
  const toml::table table = f.parse_file();
  f.reject_unknown_keys(table, "", {"dims", "type", "byte_order", "header_bytes", "spacing"});
  RawLayout layout;
  if (!table.contains("dims")) throw InputError(describe(sidecar, "missing 'dims = [x, y, z]'"));
  // Positive and representable; io/volume_limits.h refuses what no volume can be.
  const auto dims =
      f.integers3(*table.get("dims"), "", "dims", 1, std::numeric_limits<int64_t>::max());
  layout.dims = {dims[0], dims[1], dims[2]};

  std::string type;
  if (!f.optional(table, "", "type", type, "a voxel type string")) {
    throw InputError(describe(sidecar, "missing 'type' (\"u8\", \"u16\", \"i16\" or \"f32\")"));
  }
  layout.type = parse_voxel_type(type, f.where(*table.get("type")) + ": 'type' =");
  if (std::string order; f.optional(table, "", "byte_order", order, "\"little\" or \"big\"")) {
    layout.byte_order =
        parse_byte_order(order, f.where(*table.get("byte_order")) + ": 'byte_order' =");
  }
  int64_t header_bytes = 0;
  f.optional(table, "", "header_bytes", header_bytes, 0);
  layout.header_bytes = static_cast<uint64_t>(header_bytes);
  if (const toml::node* n = table.get("spacing")) layout.spacing = f.numbers3(*n, "", "spacing");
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
