#include "pipeline/level_builds.h"

#include <algorithm>
#include <chrono>
#include <optional>

#include "pipeline/box_cache_reader.h"
#include "pipeline/unit_queue.h"

namespace svx {

std::vector<std::vector<std::size_t>> claim_groups(const BuildPlan& plan, int depth, bool leaf,
                                                   const std::vector<WorkUnit>& units, int ranks) {
  std::vector<std::vector<std::size_t>> groups;
  const Index3 n = plan.layout().node_counts(depth);
  const std::size_t tiles = std::size_t((n.x + plan.tile_width() - 1) / plan.tile_width());
  const std::size_t tail = 2 * std::size_t(std::max(ranks, 1));
  const std::size_t paired_below = units.size() > tail ? units.size() - tail : 0;
  std::vector<bool> taken(units.size(), false);  // the second unit of a pair
  for (std::size_t i = 0; i < units.size(); ++i) {
    if (taken[i]) continue;
    // units come in (z, y, x) order: i + tiles is row y + 1 of the same layer and tile
    if (leaf && units[i].y % 2 == 0 && units[i].y + 1 < n.y && i + tiles < paired_below) {
      groups.push_back({i, i + tiles});
      taken[i + tiles] = true;
    } else {
      groups.push_back({i});
    }
  }
  return groups;
}

namespace {

// Until every unit in `units` is committed: the segments of the ranks that announced commits
// read again, or the whole directory when none did for a while.
void wait_for_units(WorkDirectory& work, const std::vector<WorkUnit>& units, const CommitWait& wait,
                    RankWork& stats) {
  const auto all_committed = [&] {
    return std::all_of(units.begin(), units.end(),
                       [&](const WorkUnit& u) { return work.has_unit(u); });
  };
  if (all_committed()) return;
  const auto start = std::chrono::steady_clock::now();
  for (bool first = true;; first = false) {
    const std::vector<int> ranks = wait(first);
    if (ranks.empty()) {
      work.refresh();
      ++stats.directory_refreshes;
    }
    for (int r : ranks) {
      work.refresh_rank(r);
      ++stats.segment_refreshes;
    }
    if (all_committed()) break;
  }
  stats.wait_seconds +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

void build_level(const VolumeReader& reader, const BuildContext& c, WorkDirectory& work, int depth,
                 int ranks, const UnitCallback& on_unit, RankWork& stats, const CommitWait& wait) {
  using Clock = std::chrono::steady_clock;
  const BuildPlan& plan = c.plan;
  const OctreeLayout& layout = plan.layout();
  const bool leaf = depth == layout.leaf_depth();
  const std::vector<WorkUnit> units = plan.units(depth);
  const std::vector<std::vector<std::size_t>> groups =
      claim_groups(plan, depth, leaf, units, ranks);
  UnitQueue queue(work.root(), depth);
  work.refresh();                      // what the other ranks committed so far
  std::optional<ChildLevel> children;  // made on the first inner unit this rank claims
  std::optional<BoxCacheReader> cache;
  if (leaf) cache.emplace(reader);
  for (uint64_t g = queue.claim(); g < groups.size(); g = queue.claim()) {
    if (!leaf) {
      if (!children) children.emplace(plan, c.header, work, depth + 1);
      for (std::size_t i : groups[std::size_t(g)]) {
        if (wait && !work.has_unit(units[i]))
          wait_for_units(work, children->units_for(units[i]), wait, stats);
      }
    }
    const auto start = Clock::now();
    std::vector<bool> skipped;
    for (std::size_t i : groups[std::size_t(g)]) skipped.push_back(work.has_unit(units[i]));
    if (leaf && groups[std::size_t(g)].size() == 2 && !skipped[0] && !skipped[1]) {
      const Box3 a = leaf_input_box(c, units[groups[std::size_t(g)][0]]);
      const Box3 b = leaf_input_box(c, units[groups[std::size_t(g)][1]]);
      cache->load(Box3{a.lo, b.hi});  // b lies above a in y, same x and z range
    }
    for (std::size_t k = 0; k < groups[std::size_t(g)].size(); ++k) {
      const WorkUnit& unit = units[groups[std::size_t(g)][k]];
      if (!skipped[k]) {
        if (leaf) {
          work.commit_unit(build_leaf_unit(*cache, c, unit));
          const int64_t w = layout.node_width(depth);
          const Box3 own = intersect(Box3{{unit.x_begin * w, unit.y * w, unit.z * w},
                                          {unit.x_end * w, (unit.y + 1) * w, (unit.z + 1) * w}},
                                     Box3{{0, 0, 0}, layout.dims()});
          stats.own_input_bytes += uint64_t(own.volume()) * voxel_type_size(reader.info().type);
        } else {
          children->prepare_for(unit);
          work.commit_unit(build_inner_unit(*children, c, unit));
        }
        ++stats.units_built;
      } else {
        ++stats.units_skipped;
      }
      if (k + 1 == groups[std::size_t(g)].size()) {
        stats.busy_seconds += std::chrono::duration<double>(Clock::now() - start).count();
      }
      if (on_unit) on_unit(unit, skipped[k]);
    }
  }
}

}  // namespace svx
