#include "merge/merge_levels.h"

namespace svx {
namespace {

// Builds the units of `depth` in layers [z_begin, z_end) from the committed children.
void build_layers(const BuildContext& c, const WorkDirectory& work, const UnitCallback& on_unit,
                  int depth, int64_t z_begin, int64_t z_end) {
  const BuildPlan& plan = c.plan;
  if (z_begin == z_end) return;
  ChildLevel children(plan, c.header, work, depth + 1, 0, plan.layout().node_counts(depth + 1).z);
  run_units(plan.units(depth, z_begin, z_end), work, on_unit, [&](const WorkUnit& u) {
    children.prepare_for(u);
    return build_inner_unit(children, c, u);
  });
}

}  // namespace

void build_merge_levels(const BuildContext& c, const WorkDirectory& work,
                        const UnitCallback& on_unit, int rank,
                        const std::function<void()>& level_done) {
  for (int depth = c.plan.slab_depth() - 1; depth >= 0; --depth) {
    const auto [begin, end] = c.plan.merge_layers(rank, depth);
    build_layers(c, work, on_unit, depth, begin, end);
    level_done();
  }
}

void build_merge_levels(const BuildContext& c, const WorkDirectory& work,
                        const UnitCallback& on_unit) {
  for (int depth = c.plan.slab_depth() - 1; depth >= 0; --depth) {
    build_layers(c, work, on_unit, depth, 0, c.plan.layout().node_counts(depth).z);
  }
}

}  // namespace svx
