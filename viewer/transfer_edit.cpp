#include "viewer/transfer_edit.h"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"

namespace svx::viewer {

using render::TransferFunction;

float extinction_of_opacity(float opacity) {
  if (opacity <= 0.0f) return 0.0f;
  if (opacity >= 1.0f) return render::kOpaqueExtinction;
  return std::min(float(-std::log1p(-double(opacity))), render::kOpaqueExtinction);
}

float opacity_of_extinction(float extinction) {
  if (extinction >= render::kOpaqueExtinction) return 1.0f;
  return float(1.0 - std::exp(-double(extinction)));
}

void set_point(TransferFunction& tf, double value, Color color, float extinction) {
  auto& pts = tf.points;
  for (auto& p : pts)
    if (std::fabs(p.value - value) <= 1e-6) {
      p.color = color;
      p.extinction = std::max(extinction, 0.0f);
      return;
    }
  TransferFunction::Point p;
  p.value = value;
  p.color = color;
  p.extinction = std::max(extinction, 0.0f);
  const auto at =
      std::upper_bound(pts.begin(), pts.end(), value,
                       [](double v, const TransferFunction::Point& q) { return v < q.value; });
  pts.insert(at, p);
}

bool remove_point(TransferFunction& tf, double value) {
  if (tf.points.size() <= 1) return false;
  const auto it = std::find_if(
      tf.points.begin(), tf.points.end(),
      [&](const TransferFunction::Point& p) { return std::fabs(p.value - value) <= 1e-6; });
  if (it == tf.points.end()) return false;
  tf.points.erase(it);
  return true;
}

TransferFunction::Label& label_entry(TransferFunction& tf, uint32_t value) {
  for (auto& l : tf.labels)
    if (l.value == value) return l;
  TransferFunction::Label l;
  l.value = value;
  l.extinction = 0.0f;
  const auto at =
      std::upper_bound(tf.labels.begin(), tf.labels.end(), value,
                       [](uint32_t v, const TransferFunction::Label& q) { return v < q.value; });
  return *tf.labels.insert(at, l);
}

void set_label_color(TransferFunction& tf, uint32_t value, Color color) {
  label_entry(tf, value).color = color;
}

void set_label_opacity(TransferFunction& tf, uint32_t value, float opacity) {
  label_entry(tf, value).extinction = extinction_of_opacity(opacity);
}

void set_label_visible(TransferFunction& tf, uint32_t value, bool visible) {
  label_entry(tf, value).visible = visible;
}

namespace {

std::string toml_color(const Color& c) {
  return fmt::format("[{}, {}, {}]", c[0], c[1], c[2]);
}

// TOML needs a decimal point to read a float back as float; nlohmann and the scene reader take
// either, but keep the file unambiguous.
std::string toml_float(double v) {
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

}  // namespace

void save_transfer_function(const std::filesystem::path& path, const TransferFunction& tf) {
  std::ostringstream out;
  if (path.extension() == ".toml") {
    out << "# svx transfer function (docs/RENDERING.md: a scene file's [transfer_function] "
           "table)\n";
    out << "[transfer_function]\n";
    if (tf.kind == ValueKind::kLabel) {
      out << "type = \"label\"\nlabels = [\n";
      for (const auto& l : tf.labels)
        out << fmt::format("  {{ value = {}, color = {}, extinction = {}, visible = {} }},\n",
                           l.value, toml_color(l.color), toml_float(l.extinction),
                           l.visible ? "true" : "false");
    } else {
      out << "type = \"intensity\"\npoints = [\n";
      for (const auto& p : tf.points)
        out << fmt::format("  {{ value = {}, color = {}, extinction = {} }},\n",
                           toml_float(p.value), toml_color(p.color), toml_float(p.extinction));
    }
    out << "]\n";
  } else {
    out << tf.to_json().dump(2) << "\n";
  }
  std::ofstream f(path);
  f << out.str();
  f.close();
  if (!f) throw IoError(describe_errno(path.string(), "cannot write transfer function", errno));
}

std::optional<Histogram> histogram_from_metadata(const nlohmann::json& metadata) {
  if (!metadata.is_object() || !metadata.contains("histogram")) return std::nullopt;
  const nlohmann::json& h = metadata["histogram"];
  if (!h.is_object() || !h.contains("counts") || !h["counts"].is_array()) return std::nullopt;
  Histogram r;
  r.bin_width = h.value("bin_width", 1.0);
  for (const auto& c : h["counts"])
    r.counts.push_back(c.is_number_unsigned() || c.is_number_integer() ? c.get<uint64_t>() : 0);
  return r;
}

}  // namespace svx::viewer
