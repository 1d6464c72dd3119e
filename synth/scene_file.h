#pragma once
// Scene files: the TOML description of a synthetic scene, read by `svx synth SCENE.toml` and
// written beside every generated volume as its ground truth (<name>.scene.toml). The full
// specification, with examples, is docs/SCENES.md; in short:
//
//   # World units are voxels; voxel (i,j,k) has its centre at (i+0.5, j+0.5, k+0.5) and the
//   # volume spans [0, dims]. Shapes are painted in file order: later ones override earlier.
//   [volume]
//   dims = [256, 256, 256]   # required; three integers >= 1 (x fastest on disk)
//   kind = "label"           # "label" (default) or "intensity"
//   type = "u8"              # "u8" (default) or "u16"
//   background = 0           # default 0; within the type's range; an integer for labels
//   smooth_width = 0.0       # voxels, >= 0, intensity only; 0 (default) = sharp edges
//   noise_sigma = 0.0        # sample units, >= 0, intensity only; 0 (default) = no noise
//   seed = 1                 # integer in [0, 2^63-1], default 1; seeds the noise
//
//   [[shape]]                # zero or more, painted in order
//   type = "sphere"          # center = [x,y,z], radius > 0
//   value = 1                # every shape; default 1; same range rules as background
//   # type = "box"           min = [x,y,z], max = [x,y,z]  (max >= min on every axis)
//   # type = "slab"          normal = [x,y,z] (non-zero; normalised on reading),
//   #                        offset, thickness > 0 (default 1): |n.p - offset| <= thickness/2
//   # type = "torus"         center, axis = [x,y,z] (default [0,0,1]; normalised),
//   #                        major_radius > 0, minor_radius in (0, major_radius]
//   # type = "shell"         center, radius > 0, thickness in (0, 2 radius] (default 1):
//   #                        | |p - center| - radius | <= thickness/2
//
// Numbers may be written as TOML integers or floats. Unknown tables or keys are errors (a
// misspelt key silently taking its default would corrupt the ground truth).
//
// Errors are svx::InputError "FILE:LINE:COLUMN: shape N: what was expected", shapes numbered
// from 1 in file order; an unreadable file is svx::IoError.
//
// Writing resolves every default, writes normals as stored (unit length), and prints every
// double in its shortest round-trip form, so parse_scene(format_scene(s)) == s exactly.

#include <string>
#include <string_view>

#include "synth/scene.h"

namespace svx::synth {

// `source_name` is used in error messages (normally the file path).
Scene parse_scene(std::string_view text, const std::string& source_name);
Scene load_scene(const std::string& path);

// Throws svx::InputError if the scene is invalid (Scene::check()).
std::string format_scene(const Scene& scene);
// Writes format_scene(scene) to `path` (in place; callers wanting atomicity write a temporary
// name and rename). Throws svx::IoError naming the file.
void save_scene(const Scene& scene, const std::string& path);

}  // namespace svx::synth
