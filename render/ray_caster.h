#pragma once
// The per-ray code, written once for the TBB CPU backend and the CUDA kernel (ARCHITECTURE §4,
// paper §5). One call traces one pixel:
//
//  1. clip the ray to the volume box [0, extent] (t ≥ 0, so a camera inside the volume starts
//     at its eye);
//  2. walk the cut index (render/cut_index.h) front to back with a small explicit stack: at an
//     inner node the ray's interval is cut at the node's three mid-planes, and the (at most
//     four) children it crosses are pushed in reverse ray order. Each child is chosen by the
//     point at the middle of its sub-interval, so rays in a mid-plane or through an edge or a
//     corner pick one child deterministically and empty sub-intervals are dropped;
//  3. per leaf: kEmpty is skipped (empty space, from the node summaries against the current
//     transfer function, decided on the CPU); kConstant is one segment; kBrick runs a 3D DDA
//     (Amanatides & Woo) over the brick's cells inside the leaf's interval, or fixed-step
//     trilinear sampling for the linear baseline;
//  4. per split cell with segment [t_in, t_out]: F = B → one unshaded (ambient-weighted)
//     segment; otherwise the signed plane distance f = n·q + d is evaluated at both ends
//     (q: block-local coordinates, q = (p − centre) / cell size per axis, so non-cubic spacing
//     is honoured). Its change f_out − f_in has the sign of n·d_local, the paper's ordering
//     test: f_in > 0 means F comes first. If the signs differ the plane is crossed at
//     t_plane = t_in + (t_out − t_in)·f_in / (f_in − f_out) and the first material covers
//     [t_in, t_plane], the second [t_plane, t_out]; otherwise (t_plane outside the segment, or
//     a ray parallel to the plane) only the one material is accumulated. Both are shaded with
//     the plane normal, mapped to world space as n / cell size (normals transform by the
//     inverse transpose).
//  5. optical model: extinction τ(s) and colour c(s) from the transfer table; a segment of
//     length l has α = 1 − exp(−τ·l); front-to-back compositing C += (1 − A)·α·c,
//     A += (1 − A)·α; stop when A ≥ opacity_cutoff.
//
// Effects (render/effects.h) are a template parameter: `if constexpr` removes what the scene
// does not use.

#include <cmath>
#include <cstdint>

#include "core/host_device.h"
#include "core/plane_codec.h"
#include "render/frame_view.h"
#include "render/macro_ranges.h"
#include "render/vec_math.h"

namespace svx::render {

inline constexpr float kInf = 3.0e38f;
// Octree depth ≤ 32 and each inner node pushes ≤ 4 children after popping itself.
inline constexpr int kTraversalStack = 3 * 32 + 4;

// Slab test of a ray against [lo, hi]. An axis the ray is parallel to is inside or out as a
// whole (no 0·∞).
SVX_INLINE bool clip_box(const Ray& ray, Float3 inv, Float3 lo, Float3 hi, float& t0, float& t1) {
  t0 = -kInf;
  t1 = kInf;
  for (int a = 0; a < 3; ++a) {
    if (ray.dir[a] == 0.0f) {
      if (ray.origin[a] < lo[a] || ray.origin[a] > hi[a]) return false;
      continue;
    }
    float ta = (lo[a] - ray.origin[a]) * inv[a];
    float tb = (hi[a] - ray.origin[a]) * inv[a];
    if (ta > tb) {
      const float s = ta;
      ta = tb;
      tb = s;
    }
    t0 = max_f(t0, ta);
    t1 = min_f(t1, tb);
  }
  return t1 > t0;
}

SVX_INLINE Rgba transfer(const TransferView& tf, uint32_t value) {
  return tf.table[value < tf.size ? value : tf.size - 1];
}

// Piecewise-linear lookup for interpolated (trilinear) values.
SVX_INLINE Rgba transfer_linear(const TransferView& tf, float s) {
  s = clampf(s, 0.0f, float(tf.size - 1));
  const uint32_t i = uint32_t(s);
  const uint32_t j = i + 1 < tf.size ? i + 1 : i;
  const float f = s - float(i);
  const Rgba a = tf.table[i], b = tf.table[j];
  return {a.r + (b.r - a.r) * f, a.g + (b.g - a.g) * f, a.b + (b.b - a.b) * f,
          a.a + (b.a - a.a) * f};
}

// Accumulates one segment of length l whose material has transfer entry `m`; `normal` (unit,
// world) is null for unshaded segments. t_mid is the segment's middle (depth cueing).
template <uint32_t E>
SVX_INLINE void composite(Rgba& acc, const RenderParams& p, const Ray& ray, Rgba m, float l,
                          float t_mid, const Float3* normal) {
  if (!(m.a > 0.0f) || !(l > 0.0f)) return;
  const float alpha = 1.0f - expf(-m.a * l);
  Float3 c{m.r, m.g, m.b};
  const Lighting& light = p.lighting;
  if constexpr ((E & (kShading | kSpecular)) != 0) {
    const bool headlight =
        light.light_dir.x == 0.0f && light.light_dir.y == 0.0f && light.light_dir.z == 0.0f;
    const Float3 ldir = headlight ? ray.dir * -1.0f : light.light_dir;
    if (normal != nullptr) {
      Float3 lit = c;
      if constexpr ((E & kShading) != 0) {
        lit = c * (light.ambient + light.diffuse * fabsf(dot(*normal, ldir)));
      }
      if constexpr ((E & kSpecular) != 0) {
        const Float3 h = normalize(ldir - ray.dir);
        const float s = light.specular * powf(fabsf(dot(*normal, h)), light.shininess);
        lit = lit + Float3{s, s, s};
      }
      c = lit;
    } else if constexpr ((E & kShading) != 0) {
      c = c * light.ambient;
    }
  }
  if constexpr ((E & kBoundary) != 0) {
    if (normal != nullptr) {
      const float e = 1.0f - fabsf(dot(*normal, ray.dir));
      c = c * max_f(0.0f, 1.0f - light.boundary_strength * e * e);
    }
  }
  if constexpr ((E & kFog) != 0) {
    const float f = expf(-light.fog_density * t_mid);
    c = c * f + light.fog_color * (1.0f - f);
  }
  const float w = (1.0f - acc.a) * alpha;
  acc.r += w * c.x;
  acc.g += w * c.y;
  acc.b += w * c.z;
  acc.a += w;
}

// The world box of a brick's cells and the size of one cell, for the node (depth, x, y, z).
struct BrickFrame {
  Float3 origin;
  Float3 cell;      // world size of one cell per axis
  Float3 inv_cell;  // its reciprocal: per-cell and per-sample code multiplies
};
SVX_INLINE BrickFrame brick_frame(const VolumeGeometry& g, uint32_t depth, uint32_t x, uint32_t y,
                                  uint32_t z) {
  const Float3 cell = g.spacing * g.cell_voxels(depth);
  const float s = float(g.brick_size);
  return {{float(x) * s * cell.x, float(y) * s * cell.y, float(z) * s * cell.z},
          cell,
          {1.0f / cell.x, 1.0f / cell.y, 1.0f / cell.z}};
}

// Cell index c clamped to a brick of s cells per edge.
SVX_INLINE int clamp_cell(int c, int s) {
  return c < 0 ? 0 : (c >= s ? s - 1 : c);
}

// Index in the slot of the macro cell (render/macro_ranges.h) holding cell (x, y, z), e macro
// cells per edge (cells are ≥ 0: unsigned division, a shift).
SVX_INLINE uint32_t macro_index(int x, int y, int z, uint32_t e) {
  constexpr uint32_t r = kRangeCells;
  return (uint32_t(z) / r * e + uint32_t(y) / r) * e + uint32_t(x) / r;
}

// One split cell over [t_in, t_out].
template <uint32_t E>
SVX_INLINE void split_cell(const FrameView& v, const Ray& ray, const BrickFrame& bf,
                           const int* cell, uint64_t index, float t_in, float t_out, Rgba& acc) {
  const uint16_t f = v.pool.front[index], b = v.pool.back[index];
  const float l = t_out - t_in;
  if (f == b) {
    composite<E>(acc, v.params, ray, transfer(v.tf, f), l, 0.5f * (t_in + t_out), nullptr);
    return;
  }
  const Rgba mf = transfer(v.tf, f), mb = transfer(v.tf, b);
  // Both sides transparent: compositing would add nothing (composite's first test); skip the
  // plane decode and the normal.
  if (!(mf.a > 0.0f) && !(mb.a > 0.0f)) return;
  // The normal as decoded, not unit (core/plane_codec.h): the plane's sign and its crossing do
  // not change with its scale, so the offset is scaled by |n| instead of n by 1 / |n|.
  const Plane pl = decode_plane_octahedral(v.pool.plane_codes[index]);
  const float d = pl.d * sqrtf(pl.nx * pl.nx + pl.ny * pl.ny + pl.nz * pl.nz);
  const Float3 centre{bf.origin.x + (float(cell[0]) + 0.5f) * bf.cell.x,
                      bf.origin.y + (float(cell[1]) + 0.5f) * bf.cell.y,
                      bf.origin.z + (float(cell[2]) + 0.5f) * bf.cell.z};
  const Float3 pin = ray.origin + ray.dir * t_in - centre;
  const Float3 pout = ray.origin + ray.dir * t_out - centre;
  // The plane in world units about the centre: f(p) = nc · p + d (times |n|), its normal
  // nc / |nc|.
  const Float3 nc{pl.nx * bf.inv_cell.x, pl.ny * bf.inv_cell.y, pl.nz * bf.inv_cell.z};
  const float f_in = nc.x * pin.x + nc.y * pin.y + nc.z * pin.z + d;
  const float f_out = nc.x * pout.x + nc.y * pout.y + nc.z * pout.z + d;
  const Float3 normal = normalize(nc);
  const bool front_first = f_in > 0.0f;
  const bool front_last = f_out > 0.0f;
  if (front_first == front_last) {
    composite<E>(acc, v.params, ray, front_first ? mf : mb, l, 0.5f * (t_in + t_out), &normal);
    return;
  }
  const float t_plane = t_in + l * (f_in / (f_in - f_out));
  composite<E>(acc, v.params, ray, front_first ? mf : mb, t_plane - t_in, 0.5f * (t_in + t_plane),
               &normal);
  composite<E>(acc, v.params, ray, front_first ? mb : mf, t_out - t_plane, 0.5f * (t_plane + t_out),
               &normal);
}

// Whether every sample in a macro cell (render/macro_ranges.h) is transparent, i.e. composite
// would skip each. Exact lookups (transfer(): split and nearest cells) read the entries of the
// range. Interpolated ones (trilinear): a constant macro cell's lookups are exactly its value
// (x + (x − x)·f = x) and transfer_linear reads that one entry (its blend weight is 0);
// otherwise the range is widened by one entry each side, so that float rounding of the
// interpolation and transfer_linear's blend with the next entry stay inside it, and a blend of
// two non-positive extinctions is non-positive. Either way stepping over the samples is exact.
SVX_INLINE bool macro_transparent(const FrameView& v, uint64_t range_base, uint32_t macro,
                                  bool interpolated) {
  const uint32_t lo = v.pool.macro_ranges[2 * (range_base + macro)];
  const uint32_t hi = v.pool.macro_ranges[2 * (range_base + macro) + 1];
  const uint32_t top = v.tf.size - 1;  // both lookups clamp values to [0, top]
  uint32_t a = lo < top ? lo : top, b = hi < top ? hi : top;
  if (interpolated && lo != hi) {
    a = a > 0 ? a - 1 : 0;
    b = b < top ? b + 1 : top;
  }
  return v.tf.visible_below[b + 1] == v.tf.visible_below[a];
}

// 3D DDA over the cells of a brick inside [t0, t1] (split or nearest cells).
//
// Empty-space skipping: in a macro cell whose values the transfer function leaves transparent
// (macro_transparent), the walk jumps to where it would leave the macro cell without visiting
// its cells, which would composite nothing. The walk visits cell boundaries in the order of
// (exit time, axis) — the exit times of each axis are monotone in the cell index and ties go
// to the lower axis — so the macro cell is left along the axis A of the least (time, axis) of
// the three macro-cell borders, at that border's exit time T_A, and every other axis has by
// then crossed exactly its boundaries that come before (T_A, A). The jump sets that state
// directly, with exit times from the same expression as the walk's, so the cells visited after
// it, their entry and exit times and the image are those of the cell-by-cell walk.
template <uint32_t E, bool kSplitCells>
SVX_INLINE void march_cells(const FrameView& v, const CutNode& leaf, const Ray& ray, Float3 inv,
                            float t0, float t1, Rgba& acc, RayCounters& counters) {
  const VolumeGeometry& g = v.geometry;
  const int s = g.brick_size;
  const BrickFrame bf = brick_frame(g, leaf.brick_depth, leaf.bx, leaf.by, leaf.bz);
  // The start cell is the one holding a point just past t0, so a ray entering exactly on a
  // cell face starts in the cell it enters, not the one it leaves.
  const float probe = t0 + min_f(0.5f * (t1 - t0), 1e-4f * min3(bf.cell.x, bf.cell.y, bf.cell.z));
  const Float3 p = ray.origin + ray.dir * probe - bf.origin;
  int cell[3];
  int step[3];
  for (int a = 0; a < 3; ++a) {
    int c = int(floorf(p[a] / bf.cell[a]));
    cell[a] = clamp_cell(c, s);
    step[a] = ray.dir[a] > 0.0f ? 1 : (ray.dir[a] < 0.0f ? -1 : 0);
  }
  // When the ray leaves cell c along axis a (recomputed from the index, no accumulated error).
  // Per axis the walk keeps the exit time of its current cell; a step recomputes only the axis
  // it advanced, from the same expression, so every time is that of the cell's index.
  float boundary[3];  // the cell's far side along a, from the index: c + boundary[a]
  for (int a = 0; a < 3; ++a) boundary[a] = step[a] > 0 ? 1.0f : 0.0f;
  auto exit_time = [&](int a, int c) {
    return step[a] == 0
               ? kInf
               : (bf.origin[a] + (float(c) + boundary[a]) * bf.cell[a] - ray.origin[a]) * inv[a];
  };
  auto least = [](const float(&t)[3]) {
    return t[0] <= t[1] ? (t[0] <= t[2] ? 0 : 2) : (t[1] <= t[2] ? 1 : 2);
  };
  const uint64_t base = uint64_t(leaf.slot) * v.pool.cells_per_slot;
  const float cutoff = v.params.opacity_cutoff;
  const uint32_t e = v.pool.range_edge;
  const uint64_t range_base = uint64_t(leaf.slot) * v.pool.ranges_per_slot;
  uint32_t visible_macro = ~0u;  // the macro cell last found to hold visible values
  float t_exit[3];
  for (int a = 0; a < 3; ++a) t_exit[a] = exit_time(a, cell[a]);
  float t_in = t0;
  for (;;) {
    constexpr int r = kRangeCells;
    const uint32_t m = macro_index(cell[0], cell[1], cell[2], e);
    if (m != visible_macro && !macro_transparent(v, range_base, m, false)) visible_macro = m;
    if (m != visible_macro) {
      // The macro cell's last cell along each axis in the ray's direction, and its exit.
      int last[3];
      float t_border[3];
      for (int a = 0; a < 3; ++a) {
        const int mc = cell[a] / r;  // cells are ≥ 0
        last[a] = step[a] > 0 ? ((mc + 1) * r < s ? (mc + 1) * r : s) - 1 : mc * r;
        t_border[a] = exit_time(a, last[a]);
      }
      const int axis = least(t_border);
      for (int b = 0; b < 3; ++b) {
        if (b == axis) continue;
        while (cell[b] != last[b]) {
          const float tb = exit_time(b, cell[b]);
          if (!(tb < t_border[axis] || (tb == t_border[axis] && b < axis))) break;
          cell[b] += step[b];
        }
      }
      const float t_out = min_f(max_f(t_border[axis], t_in), t1);
      if (t_out >= t1) return;
      t_in = t_out;
      cell[axis] = last[axis] + step[axis];
      if (cell[axis] < 0 || cell[axis] >= s) return;
      for (int a = 0; a < 3; ++a) t_exit[a] = exit_time(a, cell[a]);
      continue;
    }
    const int axis = least(t_exit);
    const float t_out = min_f(max_f(t_exit[axis], t_in), t1);
    if (t_out > t_in) {
      const uint64_t index = base + uint64_t(cell[0]) +
                             uint64_t(s) * (uint64_t(cell[1]) + uint64_t(s) * uint64_t(cell[2]));
      ++counters.dda_steps;
      if constexpr (kSplitCells) {
        split_cell<E>(v, ray, bf, cell, index, t_in, t_out, acc);
      } else {
        composite<E>(acc, v.params, ray, transfer(v.tf, v.pool.grid[index]), t_out - t_in,
                     0.5f * (t_in + t_out), nullptr);
      }
    }
    if (t_out >= t1 || acc.a >= cutoff) return;
    t_in = t_out;
    cell[axis] += step[axis];
    if (cell[axis] < 0 || cell[axis] >= s) return;
    t_exit[axis] = exit_time(axis, cell[axis]);
  }
}

// One axis of a trilinear lookup in a grid brick at grid coordinate g (cell centres at the
// integers): the two neighbouring cells (clamped at the brick's borders), as offsets already
// multiplied by the axis' stride, the weight of the second, and the first's index.
struct TrilinearAxis {
  uint64_t o0, o1;
  float f;
  int i0;  // its macro cell is i0 / kRangeCells (render/macro_ranges.h)
};

// ⌊g⌋ for g > −2 (every lookup of a sample inside its brick, g ≥ −1 − ε): truncation of a
// positive value, which baseline x86-64 does in one instruction where floorf is a library
// call or a compare-and-fix sequence. Below −2 it can differ from ⌊g⌋, but only where every
// cell it names clamps to cell 0, so the lookup is the same.
SVX_INLINE int floor_cell(float g) {
  return int(g + 2.0f) - 2;
}

SVX_INLINE TrilinearAxis trilinear_axis(float g, int s, uint64_t stride) {
  const int c = floor_cell(g);
  const int i0 = clamp_cell(c, s);
  const int i1 = clamp_cell(c + 1, s);
  return {uint64_t(i0) * stride, uint64_t(i1) * stride, g - float(c), i0};
}

// The eight cells of a trilinear lookup, c[x + 2y + 4z] (x, y, z: the lower or upper cell per
// axis), with the weights of the upper ones.
struct TrilinearCell {
  float c[8];
  float fx, fy, fz;
  SVX_INLINE float value() const {
    const float c00 = c[0] + (c[1] - c[0]) * fx, c10 = c[2] + (c[3] - c[2]) * fx;
    const float c01 = c[4] + (c[5] - c[4]) * fx, c11 = c[6] + (c[7] - c[6]) * fx;
    const float c0 = c00 + (c10 - c00) * fy, c1 = c01 + (c11 - c01) * fy;
    return c0 + (c1 - c0) * fz;
  }
  // The gradient of the trilinear interpolant itself, per cell of each axis: the derivative
  // along each axis of the field value() reconstructs, from the same eight cells.
  SVX_INLINE Float3 gradient() const {
    auto bilerp = [](float p, float q, float r, float t, float u, float w) {
      const float pq = p + (q - p) * u, rt = r + (t - r) * u;
      return pq + (rt - pq) * w;
    };
    return {bilerp(c[1] - c[0], c[3] - c[2], c[5] - c[4], c[7] - c[6], fy, fz),
            bilerp(c[2] - c[0], c[3] - c[1], c[6] - c[4], c[7] - c[5], fx, fz),
            bilerp(c[4] - c[0], c[5] - c[1], c[6] - c[2], c[7] - c[3], fx, fy)};
  }
};

SVX_INLINE TrilinearCell trilinear_cell(const FrameView& v, uint64_t base, const TrilinearAxis& x,
                                        const TrilinearAxis& y, const TrilinearAxis& z) {
  auto at = [&](uint64_t ox, uint64_t oy, uint64_t oz) {
    return float(v.pool.grid[base + ox + oy + oz]);
  };
  return {{at(x.o0, y.o0, z.o0), at(x.o1, y.o0, z.o0), at(x.o0, y.o1, z.o0), at(x.o1, y.o1, z.o0),
           at(x.o0, y.o0, z.o1), at(x.o1, y.o0, z.o1), at(x.o0, y.o1, z.o1), at(x.o1, y.o1, z.o1)},
          x.f,
          y.f,
          z.f};
}

// The central difference of the trilinear value along one axis, value(g + ½) − value(g − ½),
// the other two axes (u, w) at the sample's cells and weights. Both lookups read the cells
// c, c + 1, c + 2 (c = ⌊g − ½⌋, each clamped to the brick) of the same four rows and share
// their weight, and the difference is linear in the rows: per row (b − a) + ((c − b) − (b − a))·f,
// then bilinear over u and w. 12 reads instead of two lookups' 16.
SVX_INLINE float central_difference(const FrameView& v, uint64_t base, float g, int s,
                                    uint64_t stride, const TrilinearAxis& u,
                                    const TrilinearAxis& w) {
  const float lower = g - 0.5f;
  const int c = floor_cell(lower);
  const float f = lower - float(c);
  const uint64_t o0 = uint64_t(clamp_cell(c, s)) * stride;
  const uint64_t o1 = uint64_t(clamp_cell(c + 1, s)) * stride;
  const uint64_t o2 = uint64_t(clamp_cell(c + 2, s)) * stride;
  auto row = [&](uint64_t ou, uint64_t ow) {
    const uint16_t* r = v.pool.grid + base + ou + ow;
    const float a = float(r[o0]), b = float(r[o1]), cc = float(r[o2]);
    const float d0 = b - a, d1 = cc - b;
    return d0 + (d1 - d0) * f;
  };
  const float r00 = row(u.o0, w.o0), r10 = row(u.o1, w.o0);
  const float r01 = row(u.o0, w.o1), r11 = row(u.o1, w.o1);
  const float r0 = r00 + (r10 - r00) * u.f;
  const float r1 = r01 + (r11 - r01) * u.f;
  return r0 + (r1 - r0) * w.f;
}

// The macro cell holding a lookup's lower cells, as its index in the slot.
SVX_INLINE uint32_t macro_of(const TrilinearAxis (&ax)[3], uint32_t e) {
  return macro_index(ax[0].i0, ax[1].i0, ax[2].i0, e);
}

// The ray parameter where the grid coordinates g0 + gd·t leave the box of lookups whose lower
// cell along each axis lies in the macro cell of `ax` (open at the brick's borders, where
// lookups clamp into the first or last macro cell).
SVX_INLINE float macro_exit(const float (&g0)[3], const float (&gd)[3], const float (&inv_gd)[3],
                            const TrilinearAxis (&ax)[3], uint32_t e) {
  float t = kInf;
  for (int a = 0; a < 3; ++a) {
    const int m = ax[a].i0 / kRangeCells;
    float bound;
    if (gd[a] > 0.0f) {
      if (m + 1 >= int(e)) continue;
      bound = float((m + 1) * kRangeCells);
    } else if (gd[a] < 0.0f) {
      if (m == 0) continue;
      bound = float(m * kRangeCells);
    } else {
      continue;
    }
    t = min_f(t, (bound - g0[a]) * inv_gd[a]);
  }
  return t;
}

inline constexpr float kSmoothGradientPixels = 2.0f;

// Whether cells of world size `cell` along a ray leaving the eye in direction `dir` project to
// more than kSmoothGradientPixels pixels anywhere past ray parameter t (the nearest point is
// the largest: depth z = t·(dir · forward)).
SVX_INLINE bool smooth_gradient(const CameraView& camera, Float3 dir, float t, float cell) {
  const float z = t * dot(dir, camera.forward);
  return cell * camera.focal_px > kSmoothGradientPixels * z;
}

// Fixed-step trilinear sampling over [t0, t1]: n = ⌈l / h⌉ equal steps of the leaf interval,
// each sample at its step's middle standing for the whole step (opacity from the step length),
// so consecutive leaves tile the ray without gaps or overlaps. Values are trilinear in one grid
// brick, clamped at its borders (the neighbouring bricks are not fetched: the stated
// approximation of the linear baseline, a half-cell band at brick faces reconstructs with the
// nearest value along that axis). Positions are in the brick's grid coordinates, g0 + gd·t per
// axis (one multiply-add).
//
// The gradient (shading, boundary) follows the pixel footprint (smooth_gradient): where a cell
// of the leaf covers more than kSmoothGradientPixels pixels, the central difference over ± half
// a cell along each axis (central_difference: 12 reads an axis), continuous across cell faces;
// elsewhere the gradient of the interpolant itself (TrilinearCell::gradient: the sample's own
// eight cells, no reads), whose jumps at cell faces are then a pixel or two apart. At 512² of
// bonsai the two images differ by an RMSE of 0.007 and the frame is about 1.25× faster
// (docs/RENDERING.md, "The gradient by footprint").
//
// Empty-space skipping: where the macro cell holding a sample's lower cells is transparent
// (macro_transparent), every sample in it is. The lower cells' indices are monotone along the
// ray, so when sample j lies in that macro cell so does every sample between; the last such j
// is estimated from the macro cell's exit and checked (stepping back at most twice, then
// giving up on the jump). The image equals a sample-by-sample walk's; the counters count the
// samples read.
template <uint32_t E>
SVX_INLINE void march_trilinear(const FrameView& v, const CutNode& leaf, const Ray& ray, float t0,
                                float t1, Rgba& acc, RayCounters& counters) {
  const BrickFrame bf = brick_frame(v.geometry, leaf.brick_depth, leaf.bx, leaf.by, leaf.bz);
  const uint64_t base = uint64_t(leaf.slot) * v.pool.cells_per_slot;
  const int s = v.geometry.brick_size;
  const uint64_t stride[3] = {1, uint64_t(s), uint64_t(s) * uint64_t(s)};
  float g0[3], gd[3], inv_gd[3];
  for (int a = 0; a < 3; ++a) {
    g0[a] = (ray.origin[a] - bf.origin[a]) * bf.inv_cell[a] - 0.5f;
    gd[a] = ray.dir[a] * bf.inv_cell[a];
    inv_gd[a] = gd[a] != 0.0f ? 1.0f / gd[a] : 0.0f;  // macro_exit skips axes with gd = 0
  }
  const float h0 = max_f(v.params.step_cells, 1e-3f) * min3(bf.cell.x, bf.cell.y, bf.cell.z);
  const float l = t1 - t0;
  const int n = int(max_f(1.0f, ceilf(l / h0)));
  const float h = l / float(n);
  const float inv_h = float(n) / l;
  const uint32_t e = v.pool.range_edge;
  const uint64_t range_base = uint64_t(leaf.slot) * v.pool.ranges_per_slot;
  auto locate = [&](int k, TrilinearAxis(&ax)[3]) {
    const float t = t0 + (float(k) + 0.5f) * h;
    for (int a = 0; a < 3; ++a) ax[a] = trilinear_axis(g0[a] + gd[a] * t, s, stride[a]);
    return t;
  };
  const bool smooth = smooth_gradient(v.camera, ray.dir, t0, min3(bf.cell.x, bf.cell.y, bf.cell.z));
  uint32_t visible_macro = ~0u;  // the last macro cell found to hold visible values
  for (int k = 0; k < n; ++k) {
    TrilinearAxis ax[3];
    const float t = locate(k, ax);
    const uint32_t macro = macro_of(ax, e);
    if (macro != visible_macro) {
      if (macro_transparent(v, range_base, macro, true)) {
        // Sample j's middle is t0 + (j + ½)·h: the last before the exit is about ⌊x⌋.
        const float x = (macro_exit(g0, gd, inv_gd, ax, e) - t0) * inv_h - 0.5f;
        int j = x < float(k) ? k : (x < float(n - 1) ? int(x) : n - 1);
        for (int tries = 0; j > k; --j, ++tries) {
          TrilinearAxis q[3];
          locate(j, q);
          if (macro_of(q, e) == macro) break;
          if (tries == 2) {
            j = k;
            break;
          }
        }
        k = j;
        continue;
      }
      visible_macro = macro;
    }
    const TrilinearCell cell = trilinear_cell(v, base, ax[0], ax[1], ax[2]);
    const float value = cell.value();
    ++counters.dda_steps;
    const Rgba m = transfer_linear(v.tf, value);
    if constexpr ((E & (kShading | kSpecular | kBoundary)) != 0) {
      if (m.a > 0.0f) {
        const Float3 d =
            smooth
                ? Float3{central_difference(v, base, g0[0] + gd[0] * t, s, stride[0], ax[1], ax[2]),
                         central_difference(v, base, g0[1] + gd[1] * t, s, stride[1], ax[0], ax[2]),
                         central_difference(v, base, g0[2] + gd[2] * t, s, stride[2], ax[0], ax[1])}
                : cell.gradient();
        const Float3 grad{d.x * bf.inv_cell.x, d.y * bf.inv_cell.y, d.z * bf.inv_cell.z};
        const float gl = length(grad);
        if (gl > 0.0f) {
          const Float3 normal = grad * (1.0f / gl);
          composite<E>(acc, v.params, ray, m, h, t, &normal);
        } else {
          composite<E>(acc, v.params, ray, m, h, t, nullptr);
        }
      }
    } else {
      composite<E>(acc, v.params, ray, m, h, t, nullptr);
    }
    if (acc.a >= v.params.opacity_cutoff) return;
  }
}

struct TraversalEntry {
  uint32_t node;
  uint32_t depth;
  uint32_t x, y, z;
  float t0, t1;
};

// Traces the ray of pixel (px, py) and returns its premultiplied colour and opacity.
template <uint32_t E>
SVX_INLINE Rgba trace_ray(const FrameView& v, const Ray& ray, RayCounters& counters) {
  Rgba acc;
  if (v.node_count == 0) return acc;
  const Float3 inv{ray.dir.x != 0.0f ? 1.0f / ray.dir.x : kInf,
                   ray.dir.y != 0.0f ? 1.0f / ray.dir.y : kInf,
                   ray.dir.z != 0.0f ? 1.0f / ray.dir.z : kInf};
  float t0, t1;
  if (!clip_box(ray, inv, Float3{0.0f, 0.0f, 0.0f}, v.geometry.extent, t0, t1)) return acc;
  t0 = max_f(t0, 0.0f);
  if (!(t1 > t0)) return acc;

  const VolumeGeometry& g = v.geometry;
  const float cutoff = v.params.opacity_cutoff;
  TraversalEntry stack[kTraversalStack];
  int top = 0;
  stack[top++] = {0u, 0u, 0u, 0u, 0u, t0, t1};
  while (top > 0 && acc.a < cutoff) {
    const TraversalEntry e = stack[--top];
    const CutNode& node = v.nodes[e.node];
    if (node.kind == kInner) {
      const Float3 child = g.spacing * g.node_voxels(e.depth + 1);
      const Float3 mid{float(2 * e.x + 1) * child.x, float(2 * e.y + 1) * child.y,
                       float(2 * e.z + 1) * child.z};
      float cuts[5];
      int count = 0;
      cuts[count++] = e.t0;
      for (int a = 0; a < 3; ++a) {
        if (ray.dir[a] == 0.0f) continue;
        const float t = (mid[a] - ray.origin[a]) * inv[a];
        if (t > e.t0 && t < e.t1) {
          // insertion into the sorted list
          int i = count++;
          while (i > 1 && cuts[i - 1] > t) {
            cuts[i] = cuts[i - 1];
            --i;
          }
          cuts[i] = t;
        }
      }
      cuts[count] = e.t1;
      for (int i = count - 1; i >= 0; --i) {
        const float a = cuts[i], b = cuts[i + 1];
        if (!(b > a)) continue;
        const Float3 p = ray.origin + ray.dir * (0.5f * (a + b));
        const uint32_t cx = p.x >= mid.x ? 1u : 0u;
        const uint32_t cy = p.y >= mid.y ? 1u : 0u;
        const uint32_t cz = p.z >= mid.z ? 1u : 0u;
        stack[top++] = {node.first_child + (cx | (cy << 1) | (cz << 2)),
                        e.depth + 1,
                        2 * e.x + cx,
                        2 * e.y + cy,
                        2 * e.z + cz,
                        a,
                        b};
      }
      continue;
    }
    if (node.kind == kEmpty) continue;
    ++counters.leaves;
    if (node.kind == kConstant) {
      composite<E>(acc, v.params, ray, transfer(v.tf, node.value), e.t1 - e.t0,
                   0.5f * (e.t0 + e.t1), nullptr);
      continue;
    }
    switch (v.params.mode) {
      case Mode::kSplit:
        march_cells<E, true>(v, node, ray, inv, e.t0, e.t1, acc, counters);
        break;
      case Mode::kNearest:
        march_cells<E, false>(v, node, ray, inv, e.t0, e.t1, acc, counters);
        break;
      case Mode::kTrilinear:
        march_trilinear<E>(v, node, ray, e.t0, e.t1, acc, counters);
        break;
    }
  }
  return acc;
}

// One work item of the frame (render/frame_view.h's tile order): trace and store.
template <uint32_t E>
SVX_INLINE void render_item(const FrameView& v, uint64_t item) {
  int px, py;
  if (!pixel_of(item, v.camera.width, v.camera.height, px, py)) return;
  RayCounters counters;
  const Rgba c = trace_ray<E>(v, v.camera.ray(px, py), counters);
  const uint64_t i = uint64_t(py) * uint64_t(v.camera.width) + uint64_t(px);
  v.image[i] = c;
  if (v.counters != nullptr) v.counters[i] = counters;
}

}  // namespace svx::render
