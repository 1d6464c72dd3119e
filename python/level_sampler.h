#pragma once
// A level of an octree database as a dense voxel grid, for the Python module's Database.read:
// level L (0 = the leaves' resolution, the source grid) has voxels 2^L source voxels wide,
// ceil(dims / 2^L) of them per axis, and is read from depth leaf_depth − L.
//
// Split databases: a cell of depth d covers N³ voxels of level L; voxel j ∈ [0, N)³ of the
// cell has its centre at block-local q = (j + 0.5) / N − 0.5 (core/split_voxel.h) and takes F
// when n·q + d > 0, else B — the renderer's sharp reconstruction, sampled at voxel centres.
// Grid pyramids (nearest / linear): one grid value per voxel (N = 1).
// Constant nodes (no brick record) fill their voxels with their value; a node without a record
// lies under a constant ancestor, whose value it takes.
// Values are the database's sample values (8- or 16-bit); header value_offset + value_scale ·
// sample gives the source value.

#include <cstdint>
#include <span>

#include "core/index3.h"
#include "db/database_reader.h"
#include "partition/octree_layout.h"

namespace svx::python {

// Voxels per axis of `level`.
Index3 level_dims(const DatabaseHeader& h, int level);

// Fills dst (x fastest, then y, then z; box.volume() values) with the voxels of `box` (in
// level-L voxel coordinates) of `level`. Throws InputError for a level or box outside the
// database, FormatError for records that are missing or corrupt. Nodes are decoded in
// parallel (TBB).
// uint8_t for 8-bit databases (values above 255 cannot occur there), uint16_t for 16-bit.
template <typename T>
void read_level_box(const DatabaseReader& db, int level, const Box3& box, std::span<T> dst);

}  // namespace svx::python
