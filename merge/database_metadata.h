#pragma once
// The metadata record of a database (docs/FORMAT.md §"metadata"): how it was built, the value
// histogram, and a default transfer function the renderer and viewer start from.

#include <array>
#include <nlohmann/json.hpp>
#include <vector>

#include "merge/build_driver.h"
#include "pipeline/build_config.h"

namespace svx {

nlohmann::json make_database_metadata(const BuildConfig& config, const BuildReport& report,
                                      const std::string& source_path);

// Labels: one entry per label present (label 0 transparent, every other label opaque in its own
// colour, label_colour). `label_counts` (voxels per sample value, BuildReport::label_counts)
// says which labels are present; without it the histogram's bins do (exact for 8-bit values
// only). `header` (optional) names signed labels' source values in the entries.
// Intensities: a ramp over the occupied part of the histogram.
nlohmann::json default_transfer_function(ValueKind kind, const std::vector<uint64_t>& histogram,
                                         int value_bits,
                                         const std::vector<uint64_t>& label_counts = {},
                                         const DatabaseHeader* header = nullptr);

// The default colour of the label stored as sample value `sample`: a point of the R3
// low-discrepancy sequence in (hue, saturation, value), so consecutive labels differ in hue and
// no two labels of one database share a colour. Fixed per value: one atlas label has the same
// colour in every database.
std::array<double, 3> label_colour(unsigned sample);

// The metadata's `labels` object (docs/FORMAT.md §7): the label values present, in the input's
// own values (signed for i16 inputs), ascending, with their voxel counts.
nlohmann::json label_set_json(const DatabaseHeader& header,
                              const std::vector<uint64_t>& label_counts);

}  // namespace svx
