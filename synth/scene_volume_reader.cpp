#include "synth/scene_volume_reader.h"

#include <fmt/format.h>

#include <bit>
#include <charconv>
#include <cstring>
#include <map>

#include "core/error.h"
#include "synth/presets.h"
#include "synth/scene_file.h"
#include "synth/volume_generator.h"

namespace svx::synth {
namespace {

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::size_t begin = 0;
  while (true) {
    const std::size_t end = text.find(separator, begin);
    parts.push_back(text.substr(begin, end - begin));
    if (end == std::string::npos) return parts;
    begin = end + 1;
  }
}

int64_t parse_edge(const std::string& spec, const std::string& text) {
  int64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || value < 1) {
    throw InputError(fmt::format(
        "synth:{}: 'dims' = \"{}\": expected a positive integer (a cube) or X x Y x Z, e.g. "
        "1024 or 1024x1024x512",
        spec, text));
  }
  return value;
}

Scene preset_scene(const std::string& spec) {
  std::map<std::string, std::string> keys;
  for (const std::string& part : split(spec, ':')) {
    const std::size_t eq = part.find('=');
    const std::string key = part.substr(0, eq);
    if (eq == std::string::npos ||
        (key != "preset" && key != "dims" && key != "kind" && key != "type")) {
      throw InputError(fmt::format(
          "synth:{}: '{}': expected key=value with key preset, dims, kind or type", spec, part));
    }
    if (!keys.emplace(key, part.substr(eq + 1)).second) {
      throw InputError(fmt::format("synth:{}: '{}' given twice", spec, key));
    }
  }
  if (!keys.contains("dims")) {
    throw InputError(
        fmt::format("synth:{}: 'dims' missing: a preset needs its size, e.g. :dims=1024", spec));
  }
  std::vector<std::string> edges = split(keys["dims"], 'x');
  if (edges.size() != 1 && edges.size() != 3) {
    throw InputError(
        fmt::format("synth:{}: 'dims' = \"{}\": expected one or three sizes", spec, keys["dims"]));
  }
  const int64_t x = parse_edge(spec, edges[0]);
  const Index3 dims = edges.size() == 1
                          ? Index3{x, x, x}
                          : Index3{x, parse_edge(spec, edges[1]), parse_edge(spec, edges[2])};
  const std::string kind_text = keys.contains("kind") ? keys["kind"] : "label";
  const std::string type_text = keys.contains("type") ? keys["type"] : "u8";
  const ValueKind kind = parse_value_kind(kind_text, fmt::format("synth:{}: 'kind' =", spec));
  const VoxelType type = parse_sample_type(type_text, fmt::format("synth:{}: 'type' =", spec));
  try {
    return make_preset(keys["preset"], dims, kind, type);
  } catch (const InputError& e) {
    throw InputError(fmt::format("synth:{}: 'preset': {}", spec, e.what()));
  }
}

}  // namespace

SceneVolumeReader::SceneVolumeReader(Scene scene, std::string source,
                                     std::vector<std::string> files)
    : scene_(std::move(scene)) {
  scene_.validate(source);
  info_.path = std::move(source);
  info_.format = "synth";
  info_.dims = scene_.dims;
  info_.type = scene_.type;
  info_.byte_order = ByteOrder::kLittle;
  info_.data_files = std::move(files);
}

void SceneVolumeReader::read_box(const Box3& box, std::span<std::byte> dst) const {
  if (!Box3{{0, 0, 0}, scene_.dims}.contains(box) || box.empty()) {
    throw InputError(
        describe(info_.path, fmt::format("box [{}, {}) x [{}, {}) x [{}, {}) is outside the "
                                         "{}x{}x{} volume",
                                         box.lo.x, box.hi.x, box.lo.y, box.hi.y, box.lo.z, box.hi.z,
                                         scene_.dims.x, scene_.dims.y, scene_.dims.z)));
  }
  fill_box(scene_, box, dst);
  if constexpr (std::endian::native == std::endian::big) {
    if (scene_.type == VoxelType::kU16) {  // fill_box writes little-endian; callers want host order
      for (std::size_t i = 0; i + 1 < dst.size(); i += 2) std::swap(dst[i], dst[i + 1]);
    }
  }
}

std::unique_ptr<SceneVolumeReader> open_scene_volume(const std::string& spec) {
  if (spec.starts_with("preset=")) {
    return std::make_unique<SceneVolumeReader>(preset_scene(spec), "synth:" + spec,
                                               std::vector<std::string>{});
  }
  if (spec.empty()) {
    throw InputError(
        "synth:: expected a scene file (synth:SCENE.toml) or a preset (synth:preset=NAME:dims=N)");
  }
  return std::make_unique<SceneVolumeReader>(load_scene(spec), spec,
                                             std::vector<std::string>{spec});
}

}  // namespace svx::synth
