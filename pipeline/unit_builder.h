#pragma once
// Builds one work unit (partition/build_plan.h): every node of a row tile, in parallel over the
// nodes (TBB), into the records the database will store. Leaf units read their input box (the
// tile plus the overlap halo, clamped to the volume) in one read; inner units read their
// children through a ChildLevel.

#include <cstdint>
#include <vector>

#include "db/database_header.h"
#include "io/value_mapping.h"
#include "io/volume_reader.h"
#include "partition/build_plan.h"
#include "pipeline/build_config.h"
#include "pipeline/child_level.h"
#include "pipeline/unit_file.h"

namespace svx {

struct BuildContext {
  const BuildPlan& plan;
  const BuildConfig& config;
  const DatabaseHeader& header;
  ValueMapping mapping;
};

// The input box a leaf unit reads: its nodes plus the overlap halo, clamped to the volume.
Box3 leaf_input_box(const BuildContext& context, const WorkUnit& unit);
UnitFile build_leaf_unit(const VolumeReader& reader, const BuildContext& context,
                         const WorkUnit& unit);
UnitFile build_inner_unit(const ChildLevel& children, const BuildContext& context,
                          const WorkUnit& unit);

}  // namespace svx
