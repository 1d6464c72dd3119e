#include "pipeline/level_builds.h"

#include "core/error.h"
#include "pipeline/halo_slab.h"

namespace svx {
void build_rank_levels(const VolumeReader& reader, const BuildContext& c, const WorkDirectory& work,
                       int rank, HaloExchange* exchange, const UnitCallback& on_unit) {
  const BuildPlan& plan = c.plan;
  if (plan.rank_is_idle(rank)) return;
  const int leaf = plan.layout().leaf_depth();
  run_units(plan.rank_units(rank, leaf), work, on_unit,
            [&](const WorkUnit& u) { return build_leaf_unit(reader, c, u); });

  const bool halos = plan.halo_cells() > 0 && plan.ranks() > 1;
  const int64_t s = plan.layout().brick_size();
  for (int depth = leaf - 1; depth >= plan.slab_depth(); --depth) {
    const auto [own_begin, own_end] = plan.rank_layers(rank, depth + 1);
    ChildLevel children(plan, c.header, work, depth + 1, own_begin, own_end);
    if (halos) {
      if (exchange == nullptr) throw MpiError("internal: several ranks but no halo exchange");
      const bool below = rank > 0;
      const bool above = rank + 1 < plan.ranks() && !plan.rank_is_idle(rank + 1);
      const int64_t h = plan.halo_cells();
      const std::vector<uint8_t> to_below =
          below ? extract_halo(work, plan, c.header, depth + 1, own_begin * s, own_begin * s + h).serialize()
                : std::vector<uint8_t>{};
      const std::vector<uint8_t> to_above =
          above ? extract_halo(work, plan, c.header, depth + 1, own_end * s - h, own_end * s).serialize()
                : std::vector<uint8_t>{};
      auto [from_below, from_above] = exchange->exchange(to_below, to_above, below, above);
      children.set_halos(HaloSlab::parse(from_below), HaloSlab::parse(from_above));
    }
    run_units(plan.rank_units(rank, depth), work, on_unit, [&](const WorkUnit& u) {
      children.prepare_for(u);
      return build_inner_unit(children, c, u);
    });
  }
}

}  // namespace svx
