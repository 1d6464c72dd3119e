#pragma once
// The render side's enum names (one parser each, core/enum_names.h): reconstruction mode,
// backend and the effect bits, as flags, scene files and scripts spell them.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "db/database_header.h"
#include "render/frame_view.h"
#include "render/render_backend.h"

namespace svx::render {

// split, nearest, trilinear (or linear: the database's spelling of the same thing); InputError
// naming `what` (e.g. "--reconstruction") and the accepted names otherwise.
Mode parse_mode(std::string_view name, std::string_view what);
// As parse_mode, and "auto" (or empty): nullopt, the mode that suits the database.
std::optional<Mode> parse_mode_or_auto(std::string_view name, std::string_view what);
// The canonical names split, nearest, trilinear (stats JSON, the viewer's overlay).
const char* mode_name(Mode m);
// The render mode that draws a database of reconstruction r: split, nearest, trilinear.
Mode mode_for(Reconstruction r);

// cpu, cuda.
BackendKind parse_backend(std::string_view name, std::string_view what);

// "shading,specular" → bits ("none" and empty items: nothing); InputError for an unknown name.
uint32_t parse_effects(const std::string& list);
std::string effects_name(uint32_t effects);
// The bit of one effect name, or 0 when it is not one.
uint32_t effect_bit(std::string_view name);
inline constexpr const char* kEffectList = "shading, specular, fog, boundary";

}  // namespace svx::render
