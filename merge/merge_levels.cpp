#include "merge/merge_levels.h"

namespace svx {

void build_merge_levels(const BuildContext& c, const WorkDirectory& work, const UnitCallback& on_unit) {
  const BuildPlan& plan = c.plan;
  for (int depth = plan.slab_depth() - 1; depth >= 0; --depth) {
    ChildLevel children(plan, c.header, work, depth + 1, 0, plan.layout().node_counts(depth + 1).z);
    run_units(plan.merge_units(depth), work, on_unit, [&](const WorkUnit& u) {
      children.prepare_for(u);
      return build_inner_unit(children, c, u);
    });
  }
}

}  // namespace svx
