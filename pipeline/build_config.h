#pragma once
// Everything that determines a build's output. Two builds with equal BuildConfig (and the same
// input) produce identical databases, whatever the thread count.

#include <array>
#include <optional>
#include <string>
#include <utility>

#include "core/split_construction.h"
#include "core/voxel_type.h"
#include "db/database_header.h"

namespace svx {

struct BuildConfig {
  ValueKind value_kind = ValueKind::kIntensity;
  Reconstruction reconstruction = Reconstruction::kSplit;
  SplitParams split;  // the leaves' construction (split.overlap: M of the leaves)
  // M of the inner levels; unset: default_inner_overlap(value_kind). Overlap is counted in
  // samples of each level's grid, so a fixed M reaches 2^k source voxels at level k. For labels
  // M = 2 displaces the planes of coarse levels, where the block then spans curved surfaces, so
  // they default to 0; intensities default to 2, whose wider windows the error-fitted
  // construction turns into better coarse levels on CT-like data (docs/ACCURACY.md measures both).
  std::optional<int> inner_overlap;
  static constexpr int default_inner_overlap(ValueKind kind) {
    return kind == ValueKind::kIntensity ? 2 : 0;
  }
  int resolved_inner_overlap() const {
    return inner_overlap.value_or(default_inner_overlap(value_kind));
  }
  int brick_size = 32;  // S: split voxels per brick edge
  // f32 inputs: the value range mapped onto the samples, and the sample width (8 or 16).
  std::optional<std::pair<float, float>> f32_range;
  int f32_bits = 16;

  // The construction parameters of inner levels: `split` with the inner overlap.
  SplitParams inner_split() const {
    SplitParams p = split;
    p.overlap = resolved_inner_overlap();
    p.choice = split.inner_choice;
    p.side_values = split.inner_side_values;
    return p;
  }

  // What the construction of the leaves (`leaf`) or of the inner levels runs with on an input of
  // `spacing`: `split` or inner_split(), and for labels the overlap per axis in world units
  // (core/split_construction.h world_overlap). Labels take F, B and the plane from the whole
  // window's counts and barycentres, and a window reaching 5× further along z broke plates
  // thinner than it into holes and stripes (StabilityRender.AnisotropicSpacingOneToFive).
  // Intensities keep M on every axis: they fit values and plane to the own samples, the window
  // only proposes normals, and on ct-soft (1 × 1 × 1.5) the world overlap measured worse at
  // four of five levels (docs/ACCURACY.md, "Overlap in world units").
  SplitParams construction(bool leaf, const std::array<double, 3>& spacing) const {
    SplitParams p = leaf ? split : inner_split();
    if (value_kind == ValueKind::kLabel) p.axis_overlap = world_overlap(p.overlap, spacing);
    return p;
  }

  // Throws InputError naming the offending parameter.
  void validate() const;
};

}  // namespace svx
