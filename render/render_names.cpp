#include "render/render_names.h"

#include <fmt/format.h>

#include <sstream>

#include "core/enum_names.h"
#include "core/error.h"
#include "render/effects.h"

namespace svx::render {
namespace {

constexpr EnumName<Mode> kModeNames[] = {{"split", Mode::kSplit},
                                         {"nearest", Mode::kNearest},
                                         {"trilinear", Mode::kTrilinear},
                                         {"linear", Mode::kTrilinear}};
constexpr EnumName<BackendKind> kBackendNames[] = {{"cpu", BackendKind::kCpu},
                                                   {"cuda", BackendKind::kCuda}};
constexpr EnumName<uint32_t> kEffectNames[] = {
    {"shading", kShading}, {"specular", kSpecular}, {"fog", kFog}, {"boundary", kBoundary}};

}  // namespace

Mode parse_mode(std::string_view name, std::string_view what) {
  return parse_enum(kModeNames, name, what, "split, nearest or trilinear (or linear)");
}

std::optional<Mode> parse_mode_or_auto(std::string_view name, std::string_view what) {
  if (name.empty() || name == "auto") return std::nullopt;
  return parse_enum(kModeNames, name, what, "auto, split, nearest or trilinear (or linear)");
}

const char* mode_name(Mode m) {
  return enum_name(kModeNames, m).data();  // the table's names are literals
}

Mode mode_for(Reconstruction r) {
  switch (r) {
    case Reconstruction::kSplit:
      return Mode::kSplit;
    case Reconstruction::kNearest:
      return Mode::kNearest;
    case Reconstruction::kLinear:
      return Mode::kTrilinear;
  }
  return Mode::kSplit;
}

BackendKind parse_backend(std::string_view name, std::string_view what) {
  return parse_enum(kBackendNames, name, what, "cpu or cuda");
}

uint32_t effect_bit(std::string_view name) {
  for (const auto& e : kEffectNames)
    if (name == e.name) return e.value;
  return 0;
}

uint32_t parse_effects(const std::string& list) {
  uint32_t bits = 0;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty() || item == "none") continue;
    const uint32_t bit = effect_bit(item);
    if (bit == 0)
      throw InputError(fmt::format("unknown effect '{}' (known: {})", item, kEffectList));
    bits |= bit;
  }
  return bits;
}

std::string effects_name(uint32_t effects) {
  std::string s;
  for (const auto& e : kEffectNames)
    if ((effects & e.value) != 0) {
      if (!s.empty()) s.push_back(',');
      s.append(e.name);
    }
  return s.empty() ? "none" : s;
}

}  // namespace svx::render
