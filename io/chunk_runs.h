#pragma once
// The byte runs of one stored chunk that a box needs. A chunk of shape C (x, y, z) is stored as
// C.z planes of C.y rows of C.x elements, x fastest, edge chunks at their full shape. The part of
// a box inside the chunk is one run per row, and rows that follow one another in the chunk's
// storage merge: a part covering the chunk's full x extent is one run per z-plane, one covering
// full x and y is one run. The HDF5 reader (io/hdf5_reader.cpp) reads exactly these bytes of an
// uncompressed chunk instead of the whole chunk.

#include <cstdint>
#include <vector>

#include "core/index3.h"

namespace svx {

struct ByteRun {
  uint64_t offset = 0;  // from the chunk's first byte
  uint64_t bytes = 0;
  bool operator==(const ByteRun&) const = default;
};

// The runs of `part` (in the chunk's own coordinates: 0 ≤ lo < hi ≤ chunk on every axis) of a
// chunk of shape `chunk` with `element_bytes` per element, in increasing offset, each maximal.
// Empty for an empty part.
std::vector<ByteRun> chunk_byte_runs(const Index3& chunk, const Box3& part, uint64_t element_bytes);

}  // namespace svx
