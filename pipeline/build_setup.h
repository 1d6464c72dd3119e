#pragma once
// What every build derives from (input, configuration) before it starts: the database header,
// the plan's inputs, and the fingerprint a resumed build must match.

#include <nlohmann/json.hpp>
#include <string>

#include "db/database_header.h"
#include "io/volume_reader.h"
#include "partition/build_plan.h"
#include "pipeline/build_config.h"

namespace svx {

// The header a build of a volume with `config` writes (value width, mapping, layout fields).
DatabaseHeader make_database_header(const VolumeInfo& info, const BuildConfig& config);
// The plan's inputs for a build of `info` with `config` (any rank count).
PlanInputs make_plan_inputs(const VolumeInfo& info, const BuildConfig& config,
                            uint64_t memory_limit);
// Everything a resumed build must share with the interrupted one (WorkDirectory::prepare).
nlohmann::json build_fingerprint(const std::string& input, const VolumeInfo& info,
                                 const BuildConfig& config, const BuildPlan& plan);

}  // namespace svx
