#include "pipeline/level_builds.h"

#include <chrono>
#include <optional>

#include "pipeline/unit_queue.h"

namespace svx {

void build_level(const VolumeReader& reader, const BuildContext& c, const WorkDirectory& work,
                 int depth, const UnitCallback& on_unit, RankWork& stats) {
  using Clock = std::chrono::steady_clock;
  const BuildPlan& plan = c.plan;
  const OctreeLayout& layout = plan.layout();
  const bool leaf = depth == layout.leaf_depth();
  const std::vector<WorkUnit> units = plan.units(depth);
  UnitQueue queue(work.root(), depth);
  std::optional<ChildLevel> children;  // made on the first inner unit this rank builds
  for (uint64_t i = queue.claim(); i < units.size(); i = queue.claim()) {
    const WorkUnit& unit = units[std::size_t(i)];
    const auto start = Clock::now();
    const bool skipped = work.has_unit(unit);
    if (!skipped) {
      if (leaf) {
        work.commit_unit(build_leaf_unit(reader, c, unit));
        const int64_t w = layout.node_width(depth);
        const Box3 own = intersect(Box3{{unit.x_begin * w, unit.y * w, unit.z * w},
                                        {unit.x_end * w, (unit.y + 1) * w, (unit.z + 1) * w}},
                                   Box3{{0, 0, 0}, layout.dims()});
        stats.own_input_bytes += uint64_t(own.volume()) * voxel_type_size(reader.info().type);
      } else {
        if (!children) children.emplace(plan, c.header, work, depth + 1);
        children->prepare_for(unit);
        work.commit_unit(build_inner_unit(*children, c, unit));
      }
      ++stats.units_built;
    } else {
      ++stats.units_skipped;
    }
    stats.busy_seconds += std::chrono::duration<double>(Clock::now() - start).count();
    if (on_unit) on_unit(unit, skipped);
  }
}

}  // namespace svx
