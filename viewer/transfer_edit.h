#pragma once
// Edits of a transfer function (render/transfer_function.h) shared by the ImGui editor and the
// interaction script, and transfer-function files. Pure data: an edit changes the
// TransferFunction; the viewer hands the result to Renderer::set_transfer_function, which
// rebuilds the table and re-cuts without reading a brick (node summaries are kept).
//
// Files are the renderer's own forms: JSON as the database metadata's `transfer_function`
// (docs/FORMAT.md §7, TransferFunction::to_json), or TOML as a scene file's
// `[transfer_function]` table (docs/RENDERING.md), so a saved function drops into a scene.

#include <array>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <vector>

#include "render/transfer_function.h"
#include "render/transfer_resolve.h"

namespace svx::viewer {

using Color = std::array<float, 3>;

// Label opacity over one world unit of path (opacity_length 1, the scene files' default) and
// back: τ = −ln(1 − o), o ≥ 1 → kOpaqueExtinction.
float extinction_of_opacity(float opacity);
float opacity_of_extinction(float extinction);

// Intensity: replaces the control point at `value` (within 1e-6) or inserts one, kept sorted.
void set_point(render::TransferFunction& tf, double value, Color color, float extinction);
// Removes the control point at `value`; false when there is none (or it is the last one: an
// intensity function needs a point).
bool remove_point(render::TransferFunction& tf, double value);

// Label: the entry of `value`, added (visible, transparent, white) when absent.
render::TransferFunction::Label& label_entry(render::TransferFunction& tf, uint32_t value);
void set_label_color(render::TransferFunction& tf, uint32_t value, Color color);
void set_label_opacity(render::TransferFunction& tf, uint32_t value, float opacity);
void set_label_visible(render::TransferFunction& tf, uint32_t value, bool visible);

// The one reader of transfer-function files (render/transfer_resolve.h): .toml, a scene file's
// [transfer_function] table; anything else JSON. Throws InputError naming the file.
using render::load_transfer_function;
// .toml → a [transfer_function] table; anything else → JSON (TransferFunction::to_json).
// Throws IoError.
void save_transfer_function(const std::filesystem::path& path, const render::TransferFunction& tf);

// The metadata's `histogram` (docs/FORMAT.md §7): source voxels per bin of `bin_width` values.
struct Histogram {
  double bin_width = 1.0;
  std::vector<uint64_t> counts;
};
std::optional<Histogram> histogram_from_metadata(const nlohmann::json& metadata);

}  // namespace svx::viewer
