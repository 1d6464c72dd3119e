#pragma once
// The metadata record of a database (docs/FORMAT.md §"metadata"): how it was built, the value
// histogram, and a default transfer function the renderer and viewer start from.

#include <nlohmann/json.hpp>

#include "pipeline/build_config.h"
#include "merge/build_driver.h"

namespace svx {

nlohmann::json make_database_metadata(const BuildConfig& config, const BuildReport& report,
                                      const std::string& source_path);

// Labels: one entry per label present (label 0 transparent, others a distinct hue each);
// intensities: a ramp over the occupied part of the histogram.
nlohmann::json default_transfer_function(ValueKind kind, const std::vector<uint64_t>& histogram,
                                         int value_bits);

}  // namespace svx
