#pragma once
// The input of a build, by name: a volume file (io/volume_reader.h open_volume).

#include <memory>
#include <string>

#include "io/volume_reader.h"

namespace svx {

// Throws InputError naming the file (or scene) and what was wrong.
std::unique_ptr<VolumeReader> open_build_input(const std::string& spec,
                                               const VolumeOpenOptions& options = {});

}  // namespace svx
