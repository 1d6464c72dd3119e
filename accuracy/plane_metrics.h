#pragma once
// Geometric error of the split planes stored in a database against the exact surfaces of the
// synthetic scene it was built from (docs/ACCURACY.md §"Metrics").
//
// For every non-uniform cell of every stored brick (depth d, cell width w voxels):
//  * the decoded plane n·q + d = 0 is sampled on a 9 × 9 lattice in its own tangent frame
//    (spacing 0.2 of the cell) and the lattice points inside the cell [−0.5, 0.5]³ are kept;
//  * position error of the cell = mean over those points of the distance (voxels) to the
//    nearest shape surface, min_i |sd_i(p)|, with sd_i the shape's exact signed distance
//    (synth/shape.h). For scenes of disjoint shapes — all the accuracy scenes — the union of
//    the shape surfaces is exactly the set of material interfaces, so this is the exact
//    distance to the true surface;
//  * normal error of the cell = the angle (degrees, unsigned: 0–90) between n and the true
//    surface normal ∇sd_i at the nearest shape's surface, taken at the centroid of the points;
//  * a split cell whose plane misses the cell (|d| ≥ (|nx| + |ny| + |nz|)/2: every point of the
//    cell on one side — the interface was only in the overlap) is counted as plane_outside;
//  * a split cell whose centre is farther from every surface than the half-diagonal of the
//    padded block it was built from, (1/2 + M/N)·w·√3, plus 1 voxel, holds no true surface
//    within reach: it is counted as spurious (a noise split);
//    both are left out of the error statistics.
// Cells of constant nodes (no brick record) are uniform and are not visited. Also counted per
// depth: cells whose centre lies within w/2 of a surface (the surface certainly crosses the
// cell) but whose split voxel is uniform ("missed").

#include <cstdint>
#include <vector>

#include "db/database_reader.h"
#include "synth/scene.h"

namespace svx::accuracy {

struct PlaneLevelError {
  int depth = 0;
  int level = 0;               // log2 of the cell width in voxels
  double cell_width = 0.0;     // voxels
  uint64_t cells = 0;          // cells inside the volume in stored bricks
  uint64_t split_cells = 0;    // non-uniform
  uint64_t plane_outside = 0;  // split, but the plane misses the cell
  uint64_t spurious = 0;       // split, no true surface within reach
  uint64_t missed = 0;         // uniform, surface certainly crosses the cell
  double position_mean = 0.0;  // voxels, over measured split cells
  double position_rms = 0.0;
  double position_p95 = 0.0;
  double position_max = 0.0;
  double normal_mean = 0.0;  // degrees
  double normal_p95 = 0.0;
  double normal_max = 0.0;
};

// One entry per depth of the database (index = depth). Requires a split database.
std::vector<PlaneLevelError> plane_errors(const DatabaseReader& db, const synth::Scene& scene);

// log2 of the cell width (voxels) of `depth`; the level numbering used by every figure.
int level_of_depth(const DatabaseHeader& h, int depth);
// The depth whose cells are 2^level voxels wide, or −1 if the database has none.
int depth_of_level(const DatabaseHeader& h, int level);

}  // namespace svx::accuracy
