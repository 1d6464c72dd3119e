#include "merge/database_assembly.h"

#include "db/record_bytes.h"

namespace svx {

AssemblyReport assemble_database(const BuildContext& c, WorkDirectory& work,
                                 DatabaseWriter& database) {
  work.refresh();  // every rank's units
  const OctreeLayout& layout = c.plan.layout();
  AssemblyReport report;
  report.levels.resize(std::size_t(layout.depth_count()));
  report.histogram.assign(256, 0);
  if (c.config.value_kind == ValueKind::kLabel)
    report.label_counts.assign(std::size_t(1) << c.header.value_bits, 0);
  for (int depth = 0; depth <= layout.leaf_depth(); ++depth) {
    LevelReport& level = report.levels[std::size_t(depth)];
    level.depth = depth;
    for (const WorkUnit& unit : c.plan.units(depth)) {
      const UnitFile file = work.load_unit(unit);
      for (const UnitRecord& rec : file.records) {
        database.put_record(rec.key, rec.kind, rec.bytes);
        if (rec.kind == RecordKind::kBrick) {
          ++level.stored_bricks;
          level.stored_bytes += rec.bytes.size();
          continue;
        }
        ++level.nodes;
        level.cells += uint64_t(layout.cells_in_volume(rec.key).volume());
        level.split_cells += decode_node_record(rec.bytes).split_count;
      }
      for (std::size_t b = 0; b < file.histogram.size() && b < 256; ++b)
        report.histogram[b] += file.histogram[b];
      for (const auto& [value, voxels] : file.label_counts) {
        if (value < report.label_counts.size()) report.label_counts[value] += voxels;
      }
    }
  }
  return report;
}

}  // namespace svx
