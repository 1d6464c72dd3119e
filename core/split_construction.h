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
//
// Intensities, SplitChoice::kError (the default since 2026-12-16, docs/ACCURACY.md "Split
// voxels on CT-like data"): the 2-means plane above only proposes a normal. The split voxel
// is then fitted to the N³ samples it stands for (not the overlap): along that normal every
// cut between two distinct sample projections is tried, ranked by the least-squares error of
// the two sides' means (ties → the lowest cut), and the winner's F and B are the rounded means
// of the samples on each side. At N = 2 every plane partition of the eight own samples
// (core/cube_partitions.h) is ranked too, and one that beats every candidate cut wins.
// The split is kept only if that error is below (1 − split_margin) × the error of the uniform
// voxel, whose value is the rounded mean of the N³ samples; otherwise the voxel is uniform
// with that mean. Inside the winning gap the plane sits where the values of the two samples
// next to it cross (F + B) / 2 (partial volume: a boundary sample's value says how far the
// edge is), clamped to the middle 80 % of the gap so the classification stays the chosen one.
// Candidate normals: the 2-means barycentre normal, the least-squares gradient of the block's
// values, and the three axes (ties → the earlier). At inner levels F and B are the lower
// medians of the two sides instead of the means (SplitParams::inner_side_values).
// Integer sums, exact integer errors and fixed tie rules: deterministic like the rest.
// SplitChoice::kThreshold is the paper's rule above (kept for comparison: --construction).

#include <algorithm>
#include <array>
#include <cstdint>
#include <span>

#include "core/split_voxel.h"

namespace svx {

enum class TwoMeansSolver : uint8_t {
  kLloyd = 0,
  kExact = 1,
};

enum class SplitChoice : uint8_t {
  kThreshold = 0,  // the paper: split wherever 2-means separates by the threshold
  kError = 1,      // split only where it reconstructs the block's own samples better
};

// How an inner level resamples its children's split voxels (core/dominant_value.h).
enum class InnerResample : uint8_t {
  kDominant = 0,  // the value that covers more of the region: F or B (labels always)
  kMean = 1,      // intensities: the covered fractions' mean of F and B (a box filter)
};

// kError: the values of the two sides of the fitted cut.
enum class SplitValues : uint8_t {
  kMean = 0,    // rounded means: least squares on the samples (the leaves)
  kMedian = 1,  // lower medians: keeps pure values at blurred edges (the inner levels)
};

struct SplitParams {
  int block_width = 2;                 // N: 2 or 4
  int overlap = 2;                     // M: 0, 1 or 2
  double separation_threshold = 10.0;  // intensities: minimum |mean_high − mean_low|
  int max_iterations = 32;             // Lloyd cap (assignment steps)
  TwoMeansSolver solver = TwoMeansSolver::kLloyd;
  double min_barycentre_distance = 0.1;  // voxels; closer barycentres → not separable
  // Intensities only (labels always use the rule of the paper and the dominant value).
  SplitChoice choice = SplitChoice::kError;
  // The inner levels' (BuildConfig::inner_split). Their grid is already a box-filtered mean
  // (inner_resample). With the inner overlap of intensities (2) the side means fit the coarse
  // levels best (bonsai's coarsest silhouette 3.27 px against the medians' 3.55); without
  // overlap side medians were better, staying pure at the blurred edges the mean resampling
  // makes (inner_side_values; docs/ACCURACY.md measures the alternatives).
  SplitChoice inner_choice = SplitChoice::kError;
  double split_margin = 0.1;    // kError: required relative error reduction over uniform
  bool partial_volume = true;   // kError: plane at the (F + B) / 2 crossing, not mid-gap
  bool axis_candidates = true;  // kError: the three axes are candidate normals too
  SplitValues side_values = SplitValues::kMean;        // kError, the leaves
  SplitValues inner_side_values = SplitValues::kMean;  // kError, the inner levels
  InnerResample inner_resample = InnerResample::kMean;

  // The leaves' choice, and the inner levels' too where it is the paper's rule: kThreshold
  // alone gives the paper's construction at every level (an inner choice set after it wins).
  void set_choice(SplitChoice c) {
    choice = c;
    if (c == SplitChoice::kThreshold) inner_choice = c;
  }

  // The overlap each axis uses, at most `overlap` (the layers the block holds): fewer along the
  // coarse axes of label volumes (world_overlap; why: BuildConfig::construction).
  std::array<int, 3> axis_overlap{2, 2, 2};
  int overlap_along(int axis) const { return std::min(overlap, axis_overlap[std::size_t(axis)]); }

  int samples_per_edge() const { return block_width + 2 * overlap; }
  int sample_count() const { return samples_per_edge() * samples_per_edge() * samples_per_edge(); }
};

// Why a split voxel came out as it did (tests, statistics, accuracy studies).
enum class SplitOutcome : uint8_t {
  kConstant = 0,               // every sample has one value
  kInseparableValues = 1,      // intensities: cluster means closer than the threshold
  kCoincidentBarycentres = 2,  // the two classes are not linearly separable
  kSplit = 3,
  kNotBetter = 4,  // SplitChoice::kError: the fitted split is not better than uniform by the margin
};

struct SplitResult {
  SplitVoxel voxel;  // exact (unquantised) plane
  SplitOutcome outcome = SplitOutcome::kConstant;
  int iterations = 0;  // 2-means assignment steps (intensities)
};

// The overlap per axis that reaches as far into the world as `overlap` samples along the finest
// axis: round(overlap · min spacing / spacing), at most `overlap` (so unit spacing keeps it on
// every axis). Spacing 1 × 1 × 5, overlap 2: {2, 2, 0}; 1 × 1 × 1.5: {2, 2, 1}.
std::array<int, 3> world_overlap(int overlap, const std::array<double, 3>& spacing);

// `block`: the (N + 2M)³ samples of the block (M = params.overlap); along an axis whose
// overlap_along is less than M only that many of its overlap layers take part.
SplitResult construct_label_split(std::span<const uint16_t> block, const SplitParams& params);
SplitResult construct_intensity_split(std::span<const uint16_t> block, const SplitParams& params);

// The 4-byte plane code for a constructed split voxel: quantised so that the N³ samples the
// split voxel stands for are classified as by the exact plane (core/plane_codec.h). 0 for
// uniform voxels.
uint32_t encode_split_plane(const SplitVoxel& voxel, const SplitParams& params);

}  // namespace svx
