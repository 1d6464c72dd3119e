#include "pipeline/build_input.h"

#include "synth/scene_volume_reader.h"

namespace svx {

std::unique_ptr<VolumeReader> open_build_input(const std::string& spec,
                                               const VolumeOpenOptions& options) {
  constexpr std::string_view kSynth = "synth:";
  if (spec.starts_with(kSynth)) return synth::open_scene_volume(spec.substr(kSynth.size()));
  return open_volume(spec, options);
}

}  // namespace svx
