#pragma once
// Real-shaped label volumes for the label tests (tests/render/label_volume_test.cpp,
// tests/app/label_cli_test.cpp), written by the tests themselves: a slab of square label
// tiles, as an atlas looks from above. Tile (i, j) of `edge` voxels holds labels[i + grid·j]
// (0, the background, once the list runs out) through the slab's whole depth; tiles are
// aligned to 4 voxels, so every split voxel of N = 2 (and the root level's 4-voxel cells) lies
// inside one tile and the build stores each label exactly.
//
//   atlas_i16():  an int16 NIfTI-1 atlas (intent_code 1002, NIFTI_INTENT_LABEL) with labels −1,
//                 0 and 1 … 700 with gaps (no multiple of 7, nothing in 300 … 349);
//   atlas_u16():  a uint16 NRRD atlas with labels 1001, 1132, … (step 131) up to 40 170, and
//                 65 535: every label above 1000.

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/index3.h"

namespace svx::testing {

struct LabelTiles {
  int grid = 1;                 // tiles per row and column
  int edge = 4;                 // voxels per tile edge
  int depth = 4;                // slab depth in voxels
  std::vector<int32_t> labels;  // per tile, row-major; tiles beyond the list are 0

  Index3 dims() const { return {int64_t(grid) * edge, int64_t(grid) * edge, depth}; }
  int32_t tile_label(int i, int j) const {
    const std::size_t t = std::size_t(i) + std::size_t(grid) * std::size_t(j);
    return t < labels.size() ? labels[t] : 0;
  }
  int32_t at(int64_t x, int64_t y) const { return tile_label(int(x / edge), int(y / edge)); }
  // The labels present (every listed one, and 0 where tiles are left over), ascending.
  std::vector<int32_t> present() const {
    std::vector<int32_t> p(labels);
    if (labels.size() < std::size_t(grid) * std::size_t(grid)) p.push_back(0);
    std::sort(p.begin(), p.end());
    p.erase(std::unique(p.begin(), p.end()), p.end());
    return p;
  }
};

inline LabelTiles atlas_i16() {
  LabelTiles t;
  t.grid = 24;
  t.labels = {-1, 0};
  for (int32_t v = 1; v <= 700; ++v)
    if (v % 7 != 0 && (v < 300 || v > 349)) t.labels.push_back(v);
  // 559 labels; spread the background through the atlas, not only after the last label.
  for (std::size_t k = 40; k < t.labels.size(); k += 97)
    t.labels.insert(t.labels.begin() + long(k), 0);
  return t;
}

inline LabelTiles atlas_u16() {
  LabelTiles t;
  t.grid = 18;
  for (int32_t v = 1001; v <= 40170; v += 131) t.labels.push_back(v);
  t.labels.push_back(65535);
  t.labels.insert(t.labels.begin() + 5, 0);
  return t;
}

// Voxels x fastest, as 16-bit little-endian values (the host is little-endian here).
inline std::vector<uint16_t> tile_voxels(const LabelTiles& t) {
  const Index3 d = t.dims();
  std::vector<uint16_t> v;
  v.reserve(std::size_t(d.product()));
  for (int64_t z = 0; z < d.z; ++z)
    for (int64_t y = 0; y < d.y; ++y)
      for (int64_t x = 0; x < d.x; ++x) v.push_back(uint16_t(int16_t(t.at(x, y)) & 0xFFFF));
  return v;
}

// Single-file NIfTI-1 (.nii): int16 (datatype 4) with intent_code 1002, or uint16 (512).
inline void write_nifti(const std::string& path, const LabelTiles& t, bool is_signed,
                        int16_t intent_code) {
  std::vector<uint8_t> h(352, 0);
  auto put16 = [&](std::size_t at, int16_t v) { std::memcpy(&h[at], &v, 2); };
  auto put32 = [&](std::size_t at, int32_t v) { std::memcpy(&h[at], &v, 4); };
  auto putf = [&](std::size_t at, float v) { std::memcpy(&h[at], &v, 4); };
  const Index3 d = t.dims();
  put32(0, 348);
  put16(40, 3);
  put16(42, int16_t(d.x));
  put16(44, int16_t(d.y));
  put16(46, int16_t(d.z));
  for (int i = 4; i < 8; ++i) put16(40 + 2 * std::size_t(i), 1);
  put16(68, intent_code);
  put16(70, is_signed ? 4 : 512);
  put16(72, 16);
  for (int i = 0; i < 8; ++i) putf(76 + 4 * std::size_t(i), 1.0f);
  putf(108, 352.0f);
  putf(112, 1.0f);
  std::memcpy(&h[344], "n+1", 4);
  const std::vector<uint16_t> v = tile_voxels(t);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(h.data()), std::streamsize(h.size()));
  out.write(reinterpret_cast<const char*>(v.data()), std::streamsize(2 * v.size()));
  if (!out) throw std::runtime_error("cannot write " + path);
}

// NRRD with the data attached, uint16 little-endian.
inline void write_nrrd_u16(const std::string& path, const LabelTiles& t) {
  const Index3 d = t.dims();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << "NRRD0004\ntype: uint16\ndimension: 3\nsizes: " << d.x << " " << d.y << " " << d.z
      << "\nencoding: raw\nendian: little\n\n";
  const std::vector<uint16_t> v = tile_voxels(t);
  out.write(reinterpret_cast<const char*>(v.data()), std::streamsize(2 * v.size()));
  if (!out) throw std::runtime_error("cannot write " + path);
}

}  // namespace svx::testing
