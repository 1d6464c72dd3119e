#pragma once
// Node summaries (core/node_summary.h) computed from a finished brick.

#include "core/index3.h"
#include "core/node_summary.h"
#include "core/split_brick.h"

namespace svx {

// Summarises the cells of `brick` inside `cells` (brick-local cell coordinates, the part of the
// brick that lies inside the volume). Marks the node constant when every such cell is uniform
// with one value.
NodeSummary summarize_brick(const SplitBrick& brick, const Box3& cells, int value_bits);
NodeSummary summarize_brick(const GridBrick& brick, const Box3& cells, int value_bits);

}  // namespace svx
