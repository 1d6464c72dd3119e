#pragma once
// A synthetic scene as a build input: a VolumeReader (io/volume_reader.h) that evaluates the
// scene box by box as the build asks for them (synth/volume_generator.h fill_box), never
// materialising the volume, so a scale run needs no input disk and has exact ground truth. Its
// voxels are exactly those `svx synth` writes for the same scene.
//
// Spelling (after the "synth:" prefix that pipeline/build_input.h dispatches on):
//
//   synth:SCENE.toml                     a scene file (docs/SCENES.md), at its own dims
//   synth:preset=NAME:dims=D[:kind=K][:type=T]
//                                        a built-in preset (synth/presets.h) at D = "1024"
//                                        (a cube) or "1024x1024x512"; K = label (default) or
//                                        intensity; T = u8 (default) or u16
//
// Errors are svx::InputError naming the spec (or the scene file, line and column) and the key.

#include <memory>
#include <string>

#include "io/volume_reader.h"
#include "synth/scene.h"

namespace svx::synth {

class SceneVolumeReader final : public VolumeReader {
 public:
  // `source` is what info().path reports (the scene file, or the whole spec for a preset);
  // `files` the files the scene came from (for a resumed build's check).
  SceneVolumeReader(Scene scene, std::string source, std::vector<std::string> files);
  const Scene& scene() const { return scene_; }
  void read_box(const Box3& box, std::span<std::byte> dst) const override;

 private:
  Scene scene_;
};

// `spec` without the "synth:" prefix.
std::unique_ptr<SceneVolumeReader> open_scene_volume(const std::string& spec);

}  // namespace svx::synth
