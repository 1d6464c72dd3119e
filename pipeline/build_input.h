#pragma once
// The input of a build, by name: a volume file (io/volume_reader.h open_volume), or a synthetic
// scene evaluated on the fly, "synth:SCENE.toml" or "synth:preset=NAME:dims=N[:kind=K][:type=T]"
// (synth/scene_volume_reader.h). The dispatch lives here, above both io/ and synth/, so neither
// of them includes the other's dispatch.

#include <memory>
#include <string>

#include "io/volume_reader.h"

namespace svx {

// Throws InputError naming the file (or scene) and what was wrong.
std::unique_ptr<VolumeReader> open_build_input(const std::string& spec,
                                               const VolumeOpenOptions& options = {});

}  // namespace svx
