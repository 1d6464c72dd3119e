#include "synth/presets.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <string>

#include "core/error.h"

namespace svx::synth {
namespace {

constexpr std::array kPresets{
    PresetInfo{"sphere", "one sphere, off the voxel grid's symmetry by a fraction of a voxel"},
    PresetInfo{"nested-spheres", "four concentric spheres, outermost painted first"},
    PresetInfo{"intersecting",
               "box, spheres, an oblique torus, an oblique slab and a one-voxel shell, all "
               "overlapping"},
    PresetInfo{"thin-shells",
               "concentric and crossing one-voxel shells, a one-voxel oblique slab and a thin "
               "torus"},
    PresetInfo{"tiled",
               "intersecting's bounded shapes (no slab) on tiles of 256 voxels repeated over the "
               "volume: the same content per voxel at every size (cost-per-voxel scaling runs)"},
};

// The tiled preset's tile edge (voxels; smaller volumes get one tile) and shapes per tile.
constexpr double kTileEdge = 256.0;
constexpr std::size_t kShapesPerTile = 5;

// Geometry in units of the volume: c the centre, s half the smallest extent.
struct Frame {
  Vec3 c;
  double s;
  Vec3 at(double fx, double fy, double fz) const { return c + Vec3{fx, fy, fz} * s; }
};

// A one-voxel-thin shell, thinned further only where the radius is under half a voxel
// (tiny test volumes), so the shell stays valid.
Shell thin_shell(Vec3 center, double radius) {
  return Shell{center, radius, std::min(1.0, 2.0 * radius)};
}

void add_slab_through(Scene& scene, Vec3 normal, Vec3 point, double thickness) {
  const Vec3 n = normalized(normal);
  scene.shapes.push_back({Slab{n, dot(n, point), thickness}, 0.0});
}

// intersecting without its slab (which spans the whole volume): kShapesPerTile shapes in the
// cube of half-edge f.s about f.c.
void add_tile(const Frame& f, Scene& scene) {
  auto add = [&](Shape shape) { scene.shapes.push_back({shape, 0.0}); };
  add(Box{f.at(-0.6, -0.35, -0.5), f.at(0.1, 0.35, 0.5)});
  add(Sphere{f.at(0.2, 0.1, 0.0), 0.45 * f.s});
  add(Torus{f.at(-0.1, -0.1, 0.1), normalized({1.0, 1.0, 2.0}), 0.5 * f.s, 0.12 * f.s});
  add(thin_shell(f.at(0.2, 0.1, 0.0), 0.6 * f.s));
  add(Sphere{f.at(-0.45, 0.3, -0.3), 0.15 * f.s});
}

// Tiles of edge min(kTileEdge, the least extent) from the origin, covering the volume (the last
// ones cut by its faces).
void add_tiles(Vec3 extent, Scene& scene) {
  const double t = std::min({kTileEdge, extent.x, extent.y, extent.z});
  for (double z = 0.0; z < extent.z; z += t)
    for (double y = 0.0; y < extent.y; y += t)
      for (double x = 0.0; x < extent.x; x += t)
        add_tile(Frame{Vec3{x, y, z} + Vec3{t, t, t} * 0.5, 0.5 * t}, scene);
}

void build(std::string_view name, const Frame& f, Scene& scene) {
  auto add = [&](Shape shape) { scene.shapes.push_back({shape, 0.0}); };
  if (name == "sphere") {
    add(Sphere{f.c + Vec3{0.25, 0.125, 0.0625}, 0.7 * f.s});
  } else if (name == "nested-spheres") {
    for (double r : {0.85, 0.6, 0.4, 0.2}) add(Sphere{f.c, r * f.s});
  } else if (name == "intersecting") {
    add(Box{f.at(-0.6, -0.35, -0.5), f.at(0.1, 0.35, 0.5)});
    add(Sphere{f.at(0.2, 0.1, 0.0), 0.45 * f.s});
    add(Torus{f.at(-0.1, -0.1, 0.1), normalized({1.0, 1.0, 2.0}), 0.5 * f.s, 0.12 * f.s});
    add_slab_through(scene, {1.0, 2.0, 3.0}, f.c, std::max(1.0, 0.08 * f.s));
    add(thin_shell(f.at(0.2, 0.1, 0.0), 0.6 * f.s));
    add(Sphere{f.at(-0.45, 0.3, -0.3), 0.15 * f.s});
  } else if (name == "thin-shells") {
    for (double r : {0.9, 0.7, 0.5, 0.3}) add(thin_shell(f.c, r * f.s));
    add(thin_shell(f.at(0.35, -0.2, 0.1), 0.45 * f.s));
    add_slab_through(scene, {2.0, -1.0, 1.0}, f.c, 1.0);
    const double major = 0.6 * f.s;
    add(Torus{f.at(-0.05, 0.1, -0.1), normalized({0.0, 1.0, 1.0}), major, std::min(1.0, major)});
  }
}

}  // namespace

std::span<const PresetInfo> presets() {
  return kPresets;
}

Scene make_preset(std::string_view name, Index3 dims, ValueKind kind, VoxelType type) {
  const auto known = std::find_if(kPresets.begin(), kPresets.end(),
                                  [&](const PresetInfo& p) { return p.name == name; });
  if (known == kPresets.end()) {
    std::string names;
    for (const PresetInfo& p : kPresets) names += (names.empty() ? "" : ", ") + std::string{p.name};
    throw InputError(fmt::format("unknown preset '{}' (known presets: {})", name, names));
  }
  if (dims.x < 1 || dims.y < 1 || dims.z < 1) {
    throw InputError(fmt::format("preset {}: dims must be positive, got {}x{}x{}", name, dims.x,
                                 dims.y, dims.z));
  }

  Scene scene;
  scene.dims = dims;
  scene.kind = kind;
  scene.type = type;
  const Vec3 extent{static_cast<double>(dims.x), static_cast<double>(dims.y),
                    static_cast<double>(dims.z)};
  const bool tiled = name == "tiled";
  if (tiled) {
    add_tiles(extent, scene);
  } else {
    build(name, Frame{extent * 0.5, 0.5 * std::min({extent.x, extent.y, extent.z})}, scene);
  }

  const double max = scene.max_value();
  // Tiles repeat their shapes' values, so every size has the same labels / levels.
  const std::size_t pattern = tiled ? kShapesPerTile : scene.shapes.size();
  const auto count = static_cast<double>(pattern);
  for (std::size_t n = 0; n < scene.shapes.size(); ++n) {
    const auto level = static_cast<double>(n % pattern + 1);
    // Intensity levels spread over [0.25, 0.9] of the range (whole numbers, so they survive
    // a write/read of the scene file unchanged and quantise exactly when sharp).
    scene.shapes[n].value =
        kind == ValueKind::kLabel ? level : std::round(max * (0.25 + 0.65 * level / count));
  }
  if (kind == ValueKind::kIntensity) {
    scene.background = std::round(0.05 * max);
    scene.smooth_width = 1.0;
    scene.noise_sigma = std::round(0.02 * max);
    scene.seed = 1;
  }
  scene.validate(fmt::format("preset {}", name));
  return scene;
}

}  // namespace svx::synth
