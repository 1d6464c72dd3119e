#pragma once
// What a volume header may claim before any byte of it is trusted: every axis in
// [1, kMaxAxisVoxels], the voxel count at most kMaxVolumeVoxels, and the voxel bytes no more than
// the file (or, compressed, what its compressed bytes can possibly expand to) holds. Every
// reader checks its header against these first, so nothing downstream sees a product that
// overflows, a dimension of zero, or a size that would make an allocation fail.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/index3.h"
#include "core/voxel_type.h"

namespace svx {

// 16 Mi voxels per axis and 2^46 (70 T) voxels in all: far beyond any volume svx is used for, and
// small enough that box volumes times a voxel size never overflow 64 bits.
inline constexpr int64_t kMaxAxisVoxels = int64_t{1} << 24;
inline constexpr uint64_t kMaxVolumeVoxels = uint64_t{1} << 46;

// Deflate cannot expand data more than 1032:1 (RFC 1951's longest match per bit budget); a
// compressed stream of n bytes decodes to at most this many.
uint64_t max_inflated_bytes(uint64_t compressed_bytes);

// a * b, or nothing when the product does not fit 64 bits.
std::optional<uint64_t> checked_multiply(uint64_t a, uint64_t b);

// The bytes of a dims-sized array of `type`. Throws InputError naming `where` unless every axis
// is positive and at most kMaxAxisVoxels and the voxel count at most kMaxVolumeVoxels
// (checked multiplication: a product past 64 bits is refused, never wrapped).
uint64_t checked_volume_bytes(const std::string& where, Index3 dims, VoxelType type);

// Throws InputError naming `where` unless `available` bytes hold `needed` bytes of voxel data
// starting at byte `offset`: "file has 34 512 bytes, expected 4 311 227 645 952 (...)".
void check_bytes_available(const std::string& where, uint64_t offset, uint64_t needed,
                           uint64_t available, const std::string& what_holds);

// Voxel spacing from a header: NaN or ±Inf is refused (InputError naming `where` and `field`),
// unless nan_means_unknown (NRRD writes "nan" for an unknown spacing). 0, negative and unknown
// spacings are replaced (1, or |s| for a negative one) with a warning appended to `warnings`.
std::array<double, 3> checked_spacing(const std::string& where, const std::string& field,
                                      const std::array<double, 3>& spacing,
                                      std::vector<std::string>& warnings,
                                      bool nan_means_unknown = false);

}  // namespace svx
