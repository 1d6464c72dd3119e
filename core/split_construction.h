#pragma once
// Construction of one split voxel from a grid block (ARCHITECTURE §1, paper §4.1).
//
// The block holds (N + 2M)³ samples, x fastest: the N³ samples the split voxel stands for plus
// M overlap layers on every side. Sample (i, j, k), i ∈ [0, N + 2M), has its centre at
// x = i − M + 0.5 voxels from the split voxel's corner, i.e. at block-local coordinate
// q = x / N − 0.5 (core/split_voxel.h).
//
// Labels: the two most frequent labels (ties → smaller label first) become F and B; their
// barycentres p_f, p_b and counts n_f, n_b give the plane normal n = (p_f − p_b)/|p_f − p_b|
// through p = p_b + (p_f − p_b)·n_b/(n_f + n_b). One label, or |p_f − p_b| below
// min_barycentre_distance (voxels) → uniform with the most frequent label.
// Intensities: 2-means (Lloyd from min/max, or exact); means closer than separation_threshold
// → uniform with the median of the block; otherwise samples are classified by cluster and the
// label rule applies with F = median of the high cluster, B = median of the low cluster
// (coincident barycentres → uniform with the median of the larger cluster).

#include <cstdint>
#include <span>

#include "core/split_voxel.h"

namespace svx {

enum class TwoMeansSolver : uint8_t {
  kLloyd = 0,
  kExact = 1,
};

struct SplitParams {
  int block_width = 2;                   // N: 2 or 4
  int overlap = 2;                       // M: 0, 1 or 2
  double separation_threshold = 10.0;    // intensities: minimum |mean_high − mean_low|
  int max_iterations = 32;               // Lloyd cap (assignment steps)
  TwoMeansSolver solver = TwoMeansSolver::kLloyd;
  double min_barycentre_distance = 0.1;  // voxels; closer barycentres → not separable

  int samples_per_edge() const { return block_width + 2 * overlap; }
  int sample_count() const { return samples_per_edge() * samples_per_edge() * samples_per_edge(); }
};

// Why a split voxel came out as it did (tests, statistics, accuracy studies).
enum class SplitOutcome : uint8_t {
  kConstant = 0,              // every sample has one value
  kInseparableValues = 1,     // intensities: cluster means closer than the threshold
  kCoincidentBarycentres = 2, // the two classes are not linearly separable
  kSplit = 3,
};

struct SplitResult {
  SplitVoxel voxel;  // exact (unquantised) plane
  SplitOutcome outcome = SplitOutcome::kConstant;
  int iterations = 0;  // 2-means assignment steps (intensities)
};

SplitResult construct_label_split(std::span<const uint16_t> block, const SplitParams& params);
SplitResult construct_intensity_split(std::span<const uint16_t> block, const SplitParams& params);

// The 4-byte plane code for a constructed split voxel: quantised so that the N³ samples the
// split voxel stands for are classified as by the exact plane (core/plane_codec.h). 0 for
// uniform voxels.
uint32_t encode_split_plane(const SplitVoxel& voxel, const SplitParams& params);

}  // namespace svx
