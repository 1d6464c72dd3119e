#include "merge/database_assembly.h"

#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "db/record_bytes.h"

namespace svx {
namespace {

// A unit read back and its records checked, waiting for its turn to be put.
struct LoadedUnit {
  int depth = 0;
  UnitFile file;
  std::vector<DatabaseWriter::CheckedRecord> records;
};

}  // namespace

AssemblyReport assemble_database(const BuildContext& c, WorkDirectory& work,
                                 DatabaseWriter& database) {
  work.refresh();  // every rank's units
  const OctreeLayout& layout = c.plan.layout();
  AssemblyReport report;
  report.levels.resize(std::size_t(layout.depth_count()));
  for (int depth = 0; depth <= layout.leaf_depth(); ++depth)
    report.levels[std::size_t(depth)].depth = depth;
  report.histogram.assign(256, 0);
  if (c.config.value_kind == ValueKind::kLabel)
    report.label_counts.assign(std::size_t(1) << c.header.value_bits, 0);
  struct Next {
    int depth;
    WorkUnit unit;
  };
  std::vector<Next> order;  // the plan's order, level by level: the file's bytes depend on it
  for (int depth = 0; depth <= layout.leaf_depth(); ++depth) {
    for (const WorkUnit& unit : c.plan.units(depth)) order.push_back({depth, unit});
  }
  // Reading a unit back, its checksums and the records' checks run on several threads; the puts
  // run on one, in the plan's order, so the database is the same whatever the thread count.
  // The tokens bound the units held at once: threads + 1, at most 8, and under a memory limit
  // as many as fit it twice over (a unit is briefly held twice while it is parsed), at least 1.
  uint64_t tokens = uint64_t(std::clamp(tbb::this_task_arena::max_concurrency() + 1, 2, 8));
  if (const uint64_t limit = c.plan.inputs().memory_limit; limit > 0) {
    const uint64_t unit = std::max<uint64_t>(1, 2 * work.largest_unit_bytes());
    tokens = std::clamp<uint64_t>(limit / unit, 1, tokens);
  }
  // Items travel through the pipeline as indices: a cancelled pipeline (a damaged unit throws)
  // drops the items in flight without destroying them, so what they own lives here.
  std::vector<std::unique_ptr<LoadedUnit>> loaded(order.size());
  std::size_t next = 0;
  const auto take = [&](tbb::flow_control& fc) -> std::size_t {
    if (next == order.size()) fc.stop();
    return next++;
  };
  const auto load = [&](std::size_t i) {  // any thread
    auto u = std::make_unique<LoadedUnit>();
    u->depth = order[i].depth;
    u->file = work.load_unit(order[i].unit);
    u->records.reserve(u->file.records.size());
    for (const UnitRecord& rec : u->file.records)
      u->records.push_back(database.check_record(rec.key, rec.kind, rec.bytes));
    loaded[i] = std::move(u);
    return i;
  };
  const auto put = [&](std::size_t i) {  // one thread, in the plan's order
    const std::unique_ptr<LoadedUnit> u = std::move(loaded[i]);
    LevelReport& level = report.levels[std::size_t(u->depth)];
    for (const DatabaseWriter::CheckedRecord& rec : u->records) {
      database.put_record(rec);
      if (rec.kind == RecordKind::kBrick) {
        ++level.stored_bricks;
        level.stored_bytes += rec.bytes.size();
        continue;
      }
      ++level.nodes;
      level.cells += uint64_t(layout.cells_in_volume(rec.key).volume());
      level.split_cells += decode_node_record(rec.bytes).split_count;
    }
    for (std::size_t b = 0; b < u->file.histogram.size() && b < 256; ++b)
      report.histogram[b] += u->file.histogram[b];
    for (const auto& [value, voxels] : u->file.label_counts) {
      if (value < report.label_counts.size()) report.label_counts[value] += voxels;
    }
  };
  tbb::parallel_pipeline(
      std::size_t(tokens),
      tbb::make_filter<void, std::size_t>(tbb::filter_mode::serial_in_order, take) &
          tbb::make_filter<std::size_t, std::size_t>(tbb::filter_mode::parallel, load) &
          tbb::make_filter<std::size_t, void>(tbb::filter_mode::serial_in_order, put));
  return report;
}

}  // namespace svx
