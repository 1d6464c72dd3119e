#include "io/nifti_reader.h"

#include <fmt/format.h>

#include <cmath>
#include <cstring>

#include "core/error.h"
#include "io/byte_order.h"
#include "io/byte_source.h"
#include "io/dense_volume_reader.h"
#include "io/header_text.h"
#include "io/inflate_index.h"
#include "io/volume_limits.h"

namespace svx {
namespace {

constexpr std::size_t kHeaderSize = 348;

template <typename T>
T load(std::span<const std::byte> bytes, std::size_t offset, ByteOrder order) {
  std::array<std::byte, sizeof(T)> raw{};
  std::memcpy(raw.data(), bytes.data() + offset, sizeof(T));
  to_host_order(raw, sizeof(T), order);
  T v;
  std::memcpy(&v, raw.data(), sizeof(T));
  return v;
}

bool ends_with(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

NiftiHeader parse_nifti_header(std::span<const std::byte> bytes, const std::string& path) {
  if (bytes.size() < kHeaderSize) {
    throw InputError(
        describe_at(path, bytes.size(), "file ends inside the 348-byte NIfTI-1 header"));
  }
  NiftiHeader h;
  if (load<int32_t>(bytes, 0, ByteOrder::kLittle) == 348) {
    h.byte_order = ByteOrder::kLittle;
  } else if (load<int32_t>(bytes, 0, ByteOrder::kBig) == 348) {
    h.byte_order = ByteOrder::kBig;
  } else {
    throw InputError(
        describe_at(path, 0,
                    fmt::format("sizeof_hdr is {}, expected 348 (NIfTI-1) in either byte order",
                                load<int32_t>(bytes, 0, ByteOrder::kLittle))));
  }
  const char* magic = reinterpret_cast<const char*>(bytes.data() + 344);
  if (std::memcmp(magic, "ni1", 4) == 0) {
    throw InputError(describe_at(path, 344,
                                 "magic 'ni1' marks a two-file .hdr/.img NIfTI pair, "
                                 "which is not supported; expected single-file 'n+1'"));
  }
  if (std::memcmp(magic, "n+1", 4) != 0) {
    throw InputError(
        describe_at(path, 344, "bad magic, expected \"n+1\\0\" (NIfTI-1 single file)"));
  }
  const ByteOrder o = h.byte_order;
  for (std::size_t i = 0; i < 8; ++i) h.dim[i] = load<int16_t>(bytes, 40 + 2 * i, o);
  h.intent_code = load<int16_t>(bytes, 68, o);
  h.datatype = load<int16_t>(bytes, 70, o);
  h.bitpix = load<int16_t>(bytes, 72, o);
  for (std::size_t i = 0; i < 8; ++i) h.pixdim[i] = load<float>(bytes, 76 + 4 * i, o);
  h.vox_offset = load<float>(bytes, 108, o);
  h.scl_slope = load<float>(bytes, 112, o);
  h.scl_inter = load<float>(bytes, 116, o);
  return h;
}

std::unique_ptr<VolumeReader> open_nifti_volume(const std::string& path) {
  const bool gz = ends_with(header_text::lower(path), ".gz");
  std::shared_ptr<const ByteSource> source;
  std::shared_ptr<FileByteSource> file = std::make_shared<FileByteSource>(path);
  if (gz) {
    source = std::make_shared<InflateIndex>(path, 0, file->size());
  } else {
    source = file;
  }
  std::array<std::byte, kHeaderSize> bytes{};
  if (!gz && file->size() < kHeaderSize) {
    throw InputError(
        describe_at(path, file->size(), "file ends inside the 348-byte NIfTI-1 header"));
  }
  source->read_at(0, bytes);
  const NiftiHeader h = parse_nifti_header(bytes, path);

  if (h.dim[0] < 3 || h.dim[0] > 7) {
    throw InputError(
        describe_at(path, 40, fmt::format("dim[0] is {}, expected a 3-D volume", h.dim[0])));
  }
  for (int i = 4; i <= h.dim[0]; ++i) {
    if (h.dim[i] != 1) {
      throw InputError(
          describe_at(path, 40 + 2 * static_cast<unsigned>(i),
                      fmt::format("dim[{}] is {}: only 3-D volumes are supported", i, h.dim[i])));
    }
  }
  VolumeInfo info;
  info.path = path;
  info.format = "nifti";
  info.nifti_intent = h.intent_code;
  info.dims = {h.dim[1], h.dim[2], h.dim[3]};
  switch (h.datatype) {
    case 2:
      info.type = VoxelType::kU8;
      break;
    case 4:
      info.type = VoxelType::kI16;
      break;
    case 512:
      info.type = VoxelType::kU16;
      break;
    case 16:
      info.type = VoxelType::kF32;
      break;
    default:
      throw InputError(describe_at(path, 70,
                                   fmt::format("NIfTI datatype {} is not supported "
                                               "(supported: 2 uint8, 4 int16, 512 "
                                               "uint16, 16 float32)",
                                               h.datatype)));
  }
  if (h.bitpix != static_cast<int16_t>(8 * voxel_type_size(info.type))) {
    throw InputError(describe_at(
        path, 72, fmt::format("bitpix {} does not match datatype {}", h.bitpix, h.datatype)));
  }
  checked_volume_bytes(describe_at(path, 40, "dim"), info.dims, info.type);  // limits, at byte 40
  info.byte_order = h.byte_order;
  info.spacing =
      checked_spacing(path, "pixdim",
                      {static_cast<double>(h.pixdim[1]), static_cast<double>(h.pixdim[2]),
                       static_cast<double>(h.pixdim[3])},
                      info.warnings);
  if (!std::isfinite(h.scl_slope) || !std::isfinite(h.scl_inter)) {
    throw InputError(describe_at(path, 112,
                                 fmt::format("scl_slope {} / scl_inter {}: expected finite numbers",
                                             h.scl_slope, h.scl_inter)));
  }
  info.compressed = gz;

  if (!(h.vox_offset >= static_cast<float>(kHeaderSize)) || h.vox_offset > 1e15f) {
    throw InputError(
        describe_at(path, 108, fmt::format("vox_offset {} must be at least 348", h.vox_offset)));
  }
  const auto offset = static_cast<uint64_t>(h.vox_offset);
  // DenseVolumeReader checks that the file holds the voxel data from vox_offset.
  return std::make_unique<DenseVolumeReader>(std::move(info), std::move(source), offset);
}

}  // namespace svx
