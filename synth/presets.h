#pragma once
// Built-in scenes, parameterised only by volume size, value kind and sample type, so a
// benchmark can say `--preset intersecting --dims 2048` and mean the same geometry at every
// size: every position and length is a fixed fraction of the volume (s = min(dims)/2), except
// the deliberately one-voxel-thin parts, which stay one voxel thin.
//
// Label scenes number their shapes 1, 2, ... in painting order over background 0. Intensity
// scenes use evenly spaced levels over a dark background, smooth_width 1 voxel and noise
// sigma 2 % of the type's range (seed 1), so they exercise the 2-means path realistically.

#include <span>
#include <string_view>

#include "synth/scene.h"

namespace svx::synth {

struct PresetInfo {
  std::string_view name;
  std::string_view description;
};

// Every preset, in a stable order (for --help and for tests).
std::span<const PresetInfo> presets();

// Throws svx::InputError naming the known presets when `name` is not one of them, or when
// the dims are not positive.
Scene make_preset(std::string_view name, Index3 dims, ValueKind kind,
                  VoxelType type = VoxelType::kU8);

}  // namespace svx::synth
