// The TOML parsers of scenes: svx-render's scene file (render/settings_file.h) and the synthetic
// scene description (synth/scene_file.h).
#include <string_view>

#include "fuzz_support.h"
#include "render/settings_file.h"
#include "synth/scene_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string path = svx::fuzz::write_scratch("scene.toml", data, size);
  svx::fuzz::expect_clean([&] { svx::render::load_settings_file(path); });
  svx::fuzz::expect_clean([&] {
    svx::synth::parse_scene(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz");
  });
  return 0;
}
