#include "pipeline/halo_slab.h"

#include <cstring>

#include "core/error.h"
#include "core/plane_codec.h"
#include "io/record_bytes.h"
#include "pipeline/work_directory.h"

namespace svx {

SplitVoxel HaloSlab::cell(int64_t x, int64_t y, int64_t z) const {
  const std::size_t i = index(x, y, z);
  return {front[i], back[i], front[i] == back[i] ? Plane{} : decode_plane(planes[i])};
}

std::vector<uint8_t> HaloSlab::serialize() const {
  if (depth < 0) return {};
  const int64_t header[5] = {depth, z_begin, z_end, nx, ny};
  std::vector<uint8_t> out(sizeof(header) + planes.size() * 8);
  std::memcpy(out.data(), header, sizeof(header));  // same host on both ends of the exchange
  uint8_t* p = out.data() + sizeof(header);
  std::memcpy(p, planes.data(), planes.size() * 4);
  std::memcpy(p + planes.size() * 4, front.data(), front.size() * 2);
  std::memcpy(p + planes.size() * 6, back.data(), back.size() * 2);
  return out;
}

HaloSlab HaloSlab::parse(const std::vector<uint8_t>& bytes) {
  HaloSlab s;
  if (bytes.empty()) return s;
  int64_t header[5];
  if (bytes.size() < sizeof(header)) throw MpiError("halo message too short");
  std::memcpy(header, bytes.data(), sizeof(header));
  s.depth = int(header[0]);
  s.z_begin = header[1];
  s.z_end = header[2];
  s.nx = header[3];
  s.ny = header[4];
  const std::size_t n = std::size_t(s.nx * s.ny * (s.z_end - s.z_begin));
  if (bytes.size() != sizeof(header) + n * 8) throw MpiError("halo message has the wrong size");
  s.planes.resize(n);
  s.front.resize(n);
  s.back.resize(n);
  const uint8_t* p = bytes.data() + sizeof(header);
  std::memcpy(s.planes.data(), p, n * 4);
  std::memcpy(s.front.data(), p + n * 4, n * 2);
  std::memcpy(s.back.data(), p + n * 6, n * 2);
  return s;
}

HaloSlab extract_halo(const WorkDirectory& work, const BuildPlan& plan, const DatabaseHeader& header,
                      int depth, int64_t z_begin, int64_t z_end) {
  const OctreeLayout& layout = plan.layout();
  const int64_t s = layout.brick_size();
  const Index3 cells = layout.cell_counts(depth);
  HaloSlab h;
  h.depth = depth;
  h.z_begin = std::max<int64_t>(0, z_begin);
  h.z_end = std::min(cells.z, z_end);
  h.nx = cells.x;
  h.ny = cells.y;
  if (h.z_end <= h.z_begin) return h;
  const std::size_t n = std::size_t(h.nx * h.ny * (h.z_end - h.z_begin));
  h.planes.assign(n, 0);
  h.front.assign(n, 0);
  h.back.assign(n, 0);
  const int64_t node_z = h.z_begin / s;
  if ((h.z_end - 1) / s != node_z) throw Error("internal: halo spans two node layers");
  for (const WorkUnit& unit : plan.units(depth, node_z, node_z + 1)) {
    const UnitFile file = work.load_unit(unit);
    for (std::size_t i = 0; i < file.records.size(); ++i) {
      const UnitRecord& rec = file.records[i];
      if (rec.kind != RecordKind::kNode) continue;
      const NodeSummary summary = decode_node_record(rec.bytes);
      const NodeKey key = rec.key;
      const bool has_brick = i > 0 && file.records[i - 1].kind == RecordKind::kBrick &&
                             file.records[i - 1].key == key;
      SplitBrick brick;
      if (has_brick) brick = decode_split_brick_record(file.records[i - 1].bytes, header);
      const Box3 node_cells = layout.cells_in_volume(key);
      for (int64_t z = std::max(h.z_begin, node_cells.lo.z); z < std::min(h.z_end, node_cells.hi.z); ++z) {
        for (int64_t y = node_cells.lo.y; y < node_cells.hi.y; ++y) {
          for (int64_t x = node_cells.lo.x; x < node_cells.hi.x; ++x) {
            const std::size_t o = h.index(x, y, z);
            if (!has_brick) {
              h.front[o] = h.back[o] = summary.min_value;
              continue;
            }
            const std::size_t b = brick.index(int(x - int64_t(key.x) * s), int(y - int64_t(key.y) * s),
                                              int(z - int64_t(key.z) * s));
            h.planes[o] = brick.plane_codes()[b];
            h.front[o] = brick.front()[b];
            h.back[o] = brick.back()[b];
          }
        }
      }
    }
  }
  return h;
}

}  // namespace svx
