#include "io/volume_limits.h"

#include <fmt/format.h>

#include <cmath>

#include "core/error.h"

namespace svx {

uint64_t max_inflated_bytes(uint64_t compressed_bytes) {
  const std::optional<uint64_t> bound = checked_multiply(compressed_bytes, 1032);
  return bound ? *bound + 1024 : ~uint64_t{0};
}

std::optional<uint64_t> checked_multiply(uint64_t a, uint64_t b) {
  uint64_t product = 0;
  if (__builtin_mul_overflow(a, b, &product)) return std::nullopt;
  return product;
}

uint64_t checked_volume_bytes(const std::string& where, Index3 dims, VoxelType type) {
  static constexpr const char* kAxis[] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    if (dims[a] <= 0 || dims[a] > kMaxAxisVoxels) {
      throw InputError(describe(
          where, fmt::format("dimensions {}x{}x{}: the {} size {} is {}", dims.x, dims.y, dims.z,
                             kAxis[a], dims[a],
                             dims[a] <= 0 ? "not positive"
                                          : fmt::format("above the limit of {} voxels per axis",
                                                        kMaxAxisVoxels))));
    }
  }
  std::optional<uint64_t> voxels =
      checked_multiply(static_cast<uint64_t>(dims.x), static_cast<uint64_t>(dims.y));
  if (voxels) voxels = checked_multiply(*voxels, static_cast<uint64_t>(dims.z));
  if (!voxels || *voxels > kMaxVolumeVoxels) {
    throw InputError(
        describe(where, fmt::format("dimensions {}x{}x{} give more than the limit of {} voxels",
                                    dims.x, dims.y, dims.z, kMaxVolumeVoxels)));
  }
  return *voxels * voxel_type_size(type);  // < 2^48: cannot overflow
}

void check_bytes_available(const std::string& where, uint64_t offset, uint64_t needed,
                           uint64_t available, const std::string& what_holds) {
  if (offset > available || needed > available - offset) {
    throw InputError(describe(
        where, fmt::format("{} {} bytes, expected at least {} ({} bytes of voxel data from byte "
                           "{}): the header claims more data than there are",
                           what_holds, available,
                           offset > ~uint64_t{0} - needed ? ~uint64_t{0} : offset + needed, needed,
                           offset)));
  }
}

std::array<double, 3> checked_spacing(const std::string& where, const std::string& field,
                                      const std::array<double, 3>& spacing,
                                      std::vector<std::string>& warnings, bool nan_means_unknown) {
  static constexpr const char* kAxis[] = {"x", "y", "z"};
  std::array<double, 3> out = spacing;
  for (int a = 0; a < 3; ++a) {
    const double s = spacing[a];
    if (std::isnan(s) && nan_means_unknown) {
      warnings.push_back(describe(
          where, fmt::format("{}: the {} spacing is unknown (nan): using 1", field, kAxis[a])));
      out[a] = 1.0;
    } else if (!std::isfinite(s)) {
      throw InputError(
          describe(where, fmt::format("{}: the {} spacing is {}, expected a positive finite number",
                                      field, kAxis[a], s)));
    } else if (s == 0.0) {
      warnings.push_back(
          describe(where, fmt::format("{}: the {} spacing is 0: using 1", field, kAxis[a])));
      out[a] = 1.0;
    } else if (s < 0.0) {
      warnings.push_back(describe(
          where,
          fmt::format("{}: the {} spacing is negative ({}): using {}", field, kAxis[a], s, -s)));
      out[a] = -s;
    }
  }
  return out;
}

}  // namespace svx
