#pragma once
// The 1-D transfer function (ARCHITECTURE §4): what a sample value looks like. Two forms, as in the
// database metadata's `transfer_function` (docs/FORMAT.md §7) and the scene files
// (docs/RENDERING.md):
//
//  * intensity: piecewise-linear control points over sample values, each with a colour
//    (r, g, b in [0, 1]) and an extinction τ (per world unit). Below the first point and above
//    the last the end values hold.
//  * label: one entry per label with colour, opacity and a visible flag. Opacity o is the
//    opacity of a segment of `opacity_length` world units (default 1), so τ = −ln(1 − o) /
//    opacity_length; o ≥ 1 maps to kOpaqueExtinction. An entry may give `extinction` directly
//    instead. Labels not listed, and invisible ones, are transparent.
//
// It is evaluated into a table over every sample value (256 or 65536 entries) — the form the
// ray caster reads — and into a visibility summary that decides, per node summary, whether
// a node can contribute at all (empty-space skipping against the *current* function).

#include <array>
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <vector>

#include "core/node_summary.h"
#include "core/voxel_type.h"
#include "render/vec_math.h"

namespace svx::render {

inline constexpr float kOpaqueExtinction = 1.0e3f;

struct TransferFunction {
  struct Point {
    double value = 0.0;
    std::array<float, 3> color{1.0f, 1.0f, 1.0f};
    float extinction = 0.0f;
  };
  struct Label {
    uint32_t value = 0;
    std::array<float, 3> color{1.0f, 1.0f, 1.0f};
    float extinction = 0.0f;
    bool visible = true;
  };

  ValueKind kind = ValueKind::kIntensity;
  std::vector<Point> points;  // intensity, sorted by value
  std::vector<Label> labels;  // label

  // Parses the JSON form (docs/FORMAT.md §7, also what scene files hold). Throws InputError
  // naming `source` and the offending key.
  static TransferFunction from_json(const nlohmann::json& j, const char* source);
  nlohmann::json to_json() const;
};

// The evaluated table and the per-value visibility used to skip nodes.
class TransferTable {
 public:
  TransferTable() = default;
  TransferTable(const TransferFunction& tf, int value_bits);

  const std::vector<Rgba>& entries() const { return entries_; }
  // visible_below()[v]: the entries below v with τ > 0 (entries().size() + 1 values).
  const std::vector<uint32_t>& visible_below() const { return prefix_; }
  int value_bits() const { return value_bits_; }
  // Whether any value the node holds (its occupancy bins, within [min, max]) has τ > 0.
  bool visible(const NodeSummary& summary) const;
  bool visible(uint32_t value) const { return value < entries_.size() && entries_[value].a > 0.0f; }

 private:
  int value_bits_ = 8;
  std::vector<Rgba> entries_;
  std::vector<uint32_t> prefix_;  // prefix_[v] = visible values below v
  std::array<uint64_t, 4> bins_{};
};

}  // namespace svx::render
