#include "render/transfer_function.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string_view>

#include "core/error.h"

namespace svx::render {
namespace {

// Typed reads of a transfer function's JSON (a .json file, the database metadata, a scene's
// [transfer_function] table, a Python dict): a key of the wrong type or one the format does not
// have is an InputError naming `where` and the key, never a JSON library exception (the fuzz
// campaign's finding: "opacity.5 = 0" in a scene made 'opacity' a table, and j.value() threw
// nlohmann's type_error).
void reject_unknown_keys(const nlohmann::json& j, std::initializer_list<std::string_view> known,
                         const std::string& where) {
  for (const auto& [key, value] : j.items()) {
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    std::string list;
    for (const std::string_view k : known) list += (list.empty() ? "" : ", ") + std::string(k);
    throw InputError(fmt::format("{}: unknown key '{}' (expected {})", where, key, list));
  }
}

double number_or(const nlohmann::json& j, const char* key, double fallback,
                 const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end()) return fallback;
  if (!it->is_number()) throw InputError(fmt::format("{}: '{}' must be a number", where, key));
  const double v = it->get<double>();
  if (!std::isfinite(v)) throw InputError(fmt::format("{}: '{}' must be finite", where, key));
  return v;
}

bool bool_or(const nlohmann::json& j, const char* key, bool fallback, const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end()) return fallback;
  if (!it->is_boolean())
    throw InputError(fmt::format("{}: '{}' must be true or false", where, key));
  return it->get<bool>();
}

const nlohmann::json& array_at(const nlohmann::json& j, const char* key, const std::string& what) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_array()) throw InputError(what);
  return *it;
}

std::array<float, 3> parse_color(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3)
    throw InputError(fmt::format("{}: 'color' must be [r, g, b]", where));
  std::array<float, 3> c{};
  for (std::size_t i = 0; i < 3; ++i) {
    if (!j[i].is_number() || !std::isfinite(j[i].get<double>()))
      throw InputError(fmt::format("{}: 'color' must hold finite numbers", where));
    c[i] = j[i].get<float>();
  }
  return c;
}

float opacity_to_extinction(double opacity, double length) {
  if (opacity <= 0.0) return 0.0f;
  if (opacity >= 1.0) return kOpaqueExtinction;
  return float(std::min(-std::log1p(-opacity) / length, double(kOpaqueExtinction)));
}

}  // namespace

TransferFunction TransferFunction::from_json(const nlohmann::json& j, const char* source) {
  if (!j.is_object())
    throw InputError(fmt::format("{}: transfer function must be an object", source));
  TransferFunction tf;
  const auto type_it = j.find("type");
  const std::string type =
      type_it != j.end() && type_it->is_string() ? type_it->get<std::string>() : std::string{};
  if (type == "label") {
    tf.kind = ValueKind::kLabel;
    reject_unknown_keys(j, {"type", "opacity_length", "labels"}, source);
    const double length = number_or(j, "opacity_length", 1.0, source);
    if (!(length > 0.0))
      throw InputError(fmt::format("{}: 'opacity_length' must be positive", source));
    const nlohmann::json& labels = array_at(
        j, "labels", fmt::format("{}: a label transfer function needs a 'labels' array", source));
    for (std::size_t i = 0; i < labels.size(); ++i) {
      const nlohmann::json& e = labels[i];
      const std::string where = fmt::format("{}: label entry {}", source, i);
      if (!e.is_object()) throw InputError(where + ": must be a table / object");
      reject_unknown_keys(e, {"value", "label", "color", "opacity", "extinction", "visible"},
                          where);
      if (!e.contains("value") || !e["value"].is_number_integer() ||
          e["value"].get<int64_t>() < 0 || e["value"].get<int64_t>() > 65535)
        throw InputError(where + ": 'value' must be an integer label 0..65535");
      Label l;
      l.value = e["value"].get<uint32_t>();
      if (e.contains("color")) l.color = parse_color(e["color"], where);
      l.visible = bool_or(e, "visible", true, where);
      if (e.contains("extinction")) {
        l.extinction = float(number_or(e, "extinction", 0.0, where));
      } else {
        l.extinction = opacity_to_extinction(number_or(e, "opacity", 1.0, where), length);
      }
      if (!(l.extinction >= 0.0f)) throw InputError(where + ": extinction must be ≥ 0");
      tf.labels.push_back(l);
    }
  } else if (type == "intensity") {
    tf.kind = ValueKind::kIntensity;
    reject_unknown_keys(j, {"type", "points"}, source);
    const std::string needs =
        fmt::format("{}: an intensity transfer function needs a non-empty 'points' array", source);
    const nlohmann::json& points = array_at(j, "points", needs);
    if (points.empty()) throw InputError(needs);
    for (std::size_t i = 0; i < points.size(); ++i) {
      const nlohmann::json& e = points[i];
      const std::string where = fmt::format("{}: control point {}", source, i);
      if (!e.is_object()) throw InputError(where + ": must be a table / object");
      reject_unknown_keys(e, {"value", "color", "extinction"}, where);
      if (!e.contains("value") || !e["value"].is_number())
        throw InputError(where + ": 'value' must be a number");
      Point p;
      p.value = number_or(e, "value", 0.0, where);
      if (e.contains("color")) p.color = parse_color(e["color"], where);
      p.extinction = float(number_or(e, "extinction", 0.0, where));
      if (!(p.extinction >= 0.0f)) throw InputError(where + ": extinction must be ≥ 0");
      tf.points.push_back(p);
    }
    std::stable_sort(tf.points.begin(), tf.points.end(),
                     [](const Point& a, const Point& b) { return a.value < b.value; });
  } else {
    throw InputError(
        fmt::format("{}: transfer function 'type' must be \"label\" or \"intensity\"", source));
  }
  return tf;
}

nlohmann::json TransferFunction::to_json() const {
  nlohmann::json j;
  if (kind == ValueKind::kLabel) {
    j["type"] = "label";
    j["labels"] = nlohmann::json::array();
    for (const Label& l : labels)
      j["labels"].push_back({{"value", l.value},
                             {"color", {l.color[0], l.color[1], l.color[2]}},
                             {"extinction", l.extinction},
                             {"visible", l.visible}});
  } else {
    j["type"] = "intensity";
    j["points"] = nlohmann::json::array();
    for (const Point& p : points)
      j["points"].push_back({{"value", p.value},
                             {"color", {p.color[0], p.color[1], p.color[2]}},
                             {"extinction", p.extinction}});
  }
  return j;
}

TransferTable::TransferTable(const TransferFunction& tf, int value_bits)
    : value_bits_(value_bits), entries_(std::size_t(1) << value_bits) {
  const std::size_t n = entries_.size();
  if (tf.kind == ValueKind::kLabel) {
    for (const auto& l : tf.labels) {
      if (l.value >= n || !l.visible) continue;
      entries_[l.value] = {l.color[0], l.color[1], l.color[2], l.extinction};
    }
  } else if (!tf.points.empty()) {
    const auto& pts = tf.points;
    for (std::size_t v = 0; v < n; ++v) {
      const double s = double(v);
      const auto hi =
          std::upper_bound(pts.begin(), pts.end(), s,
                           [](double x, const TransferFunction::Point& p) { return x < p.value; });
      const TransferFunction::Point* a;
      const TransferFunction::Point* b;
      if (hi == pts.begin()) {
        a = b = &pts.front();
      } else if (hi == pts.end()) {
        a = b = &pts.back();
      } else {
        a = &*(hi - 1);
        b = &*hi;
      }
      const double span = b->value - a->value;
      const float f = span > 0.0 ? float((s - a->value) / span) : 0.0f;
      auto lerp = [f](float x, float y) { return x + (y - x) * f; };
      entries_[v] = {lerp(a->color[0], b->color[0]), lerp(a->color[1], b->color[1]),
                     lerp(a->color[2], b->color[2]), lerp(a->extinction, b->extinction)};
    }
  }
  prefix_.assign(n + 1, 0);
  for (std::size_t v = 0; v < n; ++v) {
    const bool vis = entries_[v].a > 0.0f;
    prefix_[v + 1] = prefix_[v] + (vis ? 1u : 0u);
    if (vis) {
      const unsigned bin = NodeSummary::occupancy_bin(uint16_t(v), value_bits);
      bins_[bin >> 6] |= uint64_t(1) << (bin & 63u);
    }
  }
}

bool TransferTable::visible(const NodeSummary& s) const {
  if (s.min_value > s.max_value) return false;
  const std::size_t lo = std::min<std::size_t>(s.min_value, entries_.size());
  const std::size_t hi = std::min<std::size_t>(std::size_t(s.max_value) + 1, entries_.size());
  if (prefix_[hi] == prefix_[lo]) return false;
  for (std::size_t w = 0; w < 4; ++w)
    if ((s.occupancy[w] & bins_[w]) != 0) return true;
  return false;
}

}  // namespace svx::render
