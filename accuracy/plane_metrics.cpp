#include "accuracy/plane_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "accuracy/image_metrics.h"
#include "core/error.h"
#include "partition/octree_layout.h"

namespace svx::accuracy {

int level_of_depth(const DatabaseHeader& h, int depth) {
  int l = 0;
  while ((1 << l) < int(h.block_width)) ++l;
  return l + (int(h.depth_count) - 1 - depth);
}

int depth_of_level(const DatabaseHeader& h, int level) {
  for (int d = 0; d < int(h.depth_count); ++d)
    if (level_of_depth(h, d) == level) return d;
  return -1;
}

namespace {

struct Nearest {
  double distance = std::numeric_limits<double>::infinity();
  int shape = -1;
};

Nearest nearest_surface(const synth::Scene& scene, synth::Vec3 p) {
  Nearest n;
  for (std::size_t i = 0; i < scene.shapes.size(); ++i) {
    const double d = std::abs(synth::signed_distance(scene.shapes[i].shape, p));
    if (d < n.distance) n = {d, int(i)};
  }
  return n;
}

synth::Vec3 surface_normal(const synth::Shape& s, synth::Vec3 p) {
  const double h = 1e-3;
  auto sd = [&](synth::Vec3 q) { return synth::signed_distance(s, q); };
  const synth::Vec3 g{sd(p + synth::Vec3{h, 0, 0}) - sd(p - synth::Vec3{h, 0, 0}),
                      sd(p + synth::Vec3{0, h, 0}) - sd(p - synth::Vec3{0, h, 0}),
                      sd(p + synth::Vec3{0, 0, h}) - sd(p - synth::Vec3{0, 0, h})};
  const double len = synth::length(g);
  return len > 0 ? g * (1.0 / len) : synth::Vec3{0, 0, 0};
}

}  // namespace

std::vector<PlaneLevelError> plane_errors(const DatabaseReader& db, const synth::Scene& scene) {
  const DatabaseHeader& h = db.header();
  if (h.reconstruction != Reconstruction::kSplit)
    throw InputError("plane_errors: not a split database");
  const OctreeLayout layout(h.dims, h.block_width, h.brick_size);
  std::vector<PlaneLevelError> out(std::size_t(h.depth_count));
  std::vector<std::vector<double>> pos(out.size()), nrm(out.size());
  for (int d = 0; d < int(h.depth_count); ++d) {
    out[std::size_t(d)].depth = d;
    out[std::size_t(d)].level = level_of_depth(h, d);
    out[std::size_t(d)].cell_width = double(layout.cell_width(d));
  }
  std::vector<NodeKey> keys;
  db.for_each_node([&](const NodeKey& k, const NodeSummary& s) {
    if (!s.is_constant()) keys.push_back(k);
  });
  const int S = h.brick_size;
  for (const NodeKey& key : keys) {
    const auto brick = db.split_brick(key);
    if (!brick) continue;
    const int d = int(key.depth);
    PlaneLevelError& e = out[std::size_t(d)];
    const double w = double(layout.cell_width(d));
    // Half-diagonal of the padded block a cell was built from (M overlap samples of w/N), + 1.
    const int m = d == int(h.depth_count) - 1 ? h.overlap : h.inner_overlap;
    const double reach = (0.5 + double(m) / double(h.block_width)) * w * 1.7320508075688772 + 1.0;
    const Box3 cells = layout.cells_in_volume(key);
    for (int64_t cz = cells.lo.z; cz < cells.hi.z; ++cz)
      for (int64_t cy = cells.lo.y; cy < cells.hi.y; ++cy)
        for (int64_t cx = cells.lo.x; cx < cells.hi.x; ++cx) {
          const int ix = int(cx - int64_t(key.x) * S), iy = int(cy - int64_t(key.y) * S),
                    iz = int(cz - int64_t(key.z) * S);
          const SplitVoxel v = brick->voxel(brick->index(ix, iy, iz));
          ++e.cells;
          const synth::Vec3 origin{double(cx) * w, double(cy) * w, double(cz) * w};
          const synth::Vec3 centre = origin + synth::Vec3{0.5 * w, 0.5 * w, 0.5 * w};
          const Nearest nc = nearest_surface(scene, centre);
          if (v.is_uniform()) {
            if (nc.distance < 0.5 * w) ++e.missed;
            continue;
          }
          ++e.split_cells;
          // A plane that misses the cell leaves it effectively uniform (every point on one side).
          if (std::abs(v.plane.d) >=
              0.5f * (std::abs(v.plane.nx) + std::abs(v.plane.ny) + std::abs(v.plane.nz))) {
            ++e.plane_outside;
            continue;
          }
          if (nc.distance > reach) {
            ++e.spurious;
            continue;
          }
          const synth::Vec3 n{v.plane.nx, v.plane.ny, v.plane.nz};
          // Tangent frame of the plane; c0 = the plane point closest to the cell centre.
          const synth::Vec3 a = std::abs(n.x) < 0.9 ? synth::Vec3{1, 0, 0} : synth::Vec3{0, 1, 0};
          const synth::Vec3 t1 = synth::normalized(a - n * synth::dot(a, n));
          const synth::Vec3 t2{n.y * t1.z - n.z * t1.y, n.z * t1.x - n.x * t1.z,
                               n.x * t1.y - n.y * t1.x};
          const synth::Vec3 c0 = n * (-double(v.plane.d));
          double sum = 0.0;
          int count = 0;
          synth::Vec3 centroid{0, 0, 0};
          for (int j = -4; j <= 4; ++j)
            for (int i = -4; i <= 4; ++i) {
              const synth::Vec3 q = c0 + t1 * (0.2 * i) + t2 * (0.2 * j);
              if (std::abs(q.x) > 0.5 || std::abs(q.y) > 0.5 || std::abs(q.z) > 0.5) continue;
              const synth::Vec3 p = origin + (q + synth::Vec3{0.5, 0.5, 0.5}) * w;
              sum += nearest_surface(scene, p).distance;
              centroid = centroid + p;
              ++count;
            }
          if (count == 0) {  // the plane only clips a corner: measure at its closest point
            const synth::Vec3 q{std::clamp(c0.x, -0.5, 0.5), std::clamp(c0.y, -0.5, 0.5),
                                std::clamp(c0.z, -0.5, 0.5)};
            const synth::Vec3 p = origin + (q + synth::Vec3{0.5, 0.5, 0.5}) * w;
            sum = nearest_surface(scene, p).distance;
            centroid = p;
            count = 1;
          } else {
            centroid = centroid * (1.0 / count);
          }
          pos[std::size_t(d)].push_back(sum / count);
          const Nearest nn = nearest_surface(scene, centroid);
          const synth::Vec3 g = surface_normal(scene.shapes[std::size_t(nn.shape)].shape, centroid);
          const double c = std::min(1.0, std::abs(synth::dot(g, n)));
          nrm[std::size_t(d)].push_back(std::acos(c) * 180.0 / std::numbers::pi);
        }
  }
  for (std::size_t d = 0; d < out.size(); ++d) {
    PlaneLevelError& e = out[d];
    const auto& p = pos[d];
    const auto& n = nrm[d];
    if (!p.empty()) {
      const Distribution position = distribution(p), normal = distribution(n);
      e.position_mean = position.mean;
      e.position_rms = position.rms;
      e.position_p95 = position.p95;
      e.position_max = position.max;
      e.normal_mean = normal.mean;
      e.normal_p95 = normal.p95;
      e.normal_max = normal.max;
    }
  }
  return out;
}

}  // namespace svx::accuracy
