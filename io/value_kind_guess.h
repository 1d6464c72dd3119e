#pragma once
// Which kind of values a volume holds when the user does not say (svx-build and svx-accuracy
// without --kind): segmentation labels or measured intensities. The guess and its reason are
// printed, and --kind overrides it. In order:
//
//   1. f32 voxels                                   -> intensity (labels need an integer type)
//   2. NIfTI intent_code 1002 (label) or 1003 (NeuroNames)  -> label
//   3. a file name containing label, seg, atlas, parc or mask (any case) -> label
//   4. an integer volume whose sampled voxels hold few distinct values (at most 64 for 8-bit,
//      4096 for 16-bit types) that are piecewise constant (of neighbouring voxel pairs along x
//      with a non-zero voxel, at least 60 % equal; noise makes scans far less) -> label
//   5. otherwise                                    -> intensity
//
// The content test reads at most kGuessSlices z-slices spread evenly over the volume.

#include <string>

#include "core/voxel_type.h"
#include "io/volume_reader.h"

namespace svx {

inline constexpr int kGuessSlices = 16;

struct ValueKindGuess {
  ValueKind kind = ValueKind::kIntensity;
  std::string reason;  // "NIfTI intent_code 1002 (NIFTI_INTENT_LABEL)", …
};

ValueKindGuess guess_value_kind(const VolumeReader& reader);

}  // namespace svx
