#include "merge/database_metadata.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/split_names.h"
#include "core/voxel_type.h"

namespace svx {
namespace {

std::array<double, 3> hsv_to_rgb(double hue_degrees, double s, double v) {
  const double h = std::fmod(hue_degrees, 360.0) / 60.0;
  const double c = v * s, x = c * (1.0 - std::fabs(std::fmod(h, 2.0) - 1.0)), m = v - c;
  std::array<double, 3> rgb{};
  switch (int(h)) {
    case 0:
      rgb = {c, x, 0};
      break;
    case 1:
      rgb = {x, c, 0};
      break;
    case 2:
      rgb = {0, c, x};
      break;
    case 3:
      rgb = {0, x, c};
      break;
    case 4:
      rgb = {x, 0, c};
      break;
    default:
      rgb = {c, 0, x};
      break;
  }
  return {rgb[0] + m, rgb[1] + m, rgb[2] + m};
}

// The overlap layers each axis of a construction uses, x, y, z.
nlohmann::json used_overlap(const SplitParams& p) {
  return {p.overlap_along(0), p.overlap_along(1), p.overlap_along(2)};
}

}  // namespace

std::array<double, 3> label_colour(unsigned sample) {
  // R3 sequence (Roberts): the fractional parts of n·(1/φ3, 1/φ3², 1/φ3³), φ3 the plastic
  // number; hue over the full circle, saturation in [0.45, 0.95], value in [0.6, 1].
  constexpr double a1 = 0.8191725133961645, a2 = 0.6710436067037893, a3 = 0.5497004779019703;
  const double n = double(sample);
  const double h = std::fmod(0.5 + a1 * n, 1.0), s = std::fmod(0.5 + a2 * n, 1.0),
               v = std::fmod(0.5 + a3 * n, 1.0);
  return hsv_to_rgb(360.0 * h, 0.45 + 0.5 * s, 0.6 + 0.4 * v);
}

nlohmann::json label_set_json(const DatabaseHeader& header,
                              const std::vector<uint64_t>& label_counts) {
  std::vector<std::pair<int64_t, uint64_t>> present;
  for (std::size_t v = 0; v < label_counts.size(); ++v) {
    if (label_counts[v] != 0)
      present.emplace_back(int64_t(header.source_value(uint16_t(v))), label_counts[v]);
  }
  std::sort(present.begin(), present.end());
  nlohmann::json values = nlohmann::json::array(), voxels = nlohmann::json::array();
  for (const auto& [value, count] : present) {
    values.push_back(value);
    voxels.push_back(count);
  }
  return {{"count", present.size()}, {"values", values}, {"voxels", voxels}};
}

nlohmann::json default_transfer_function(ValueKind kind, const std::vector<uint64_t>& histogram,
                                         int value_bits, const std::vector<uint64_t>& label_counts,
                                         const DatabaseHeader* header) {
  const unsigned bin_width = value_bits <= 8 ? 1u : 256u;
  if (kind == ValueKind::kLabel) {
    nlohmann::json labels = nlohmann::json::array();
    auto add = [&](unsigned sample) {
      const auto rgb = label_colour(sample);
      nlohmann::json e = {{"value", sample},
                          {"color", {rgb[0], rgb[1], rgb[2]}},
                          {"opacity", sample == 0 ? 0.0 : 1.0}};
      if (header != nullptr && header->signed_labels() &&
          header->source_value(uint16_t(sample)) != double(sample)) {
        e["label"] = int64_t(header->source_value(uint16_t(sample)));
      }
      labels.push_back(std::move(e));
    };
    if (!label_counts.empty()) {
      for (unsigned v = 0; v < label_counts.size(); ++v)
        if (label_counts[v] != 0) add(v);
    } else {
      // No exact label set (callers without a build report): the histogram's bins, each listed
      // by its first value — exact for 8-bit values only.
      for (unsigned bin = 0; bin < histogram.size(); ++bin)
        if (histogram[bin] != 0) add(bin * bin_width);
    }
    return {{"type", "label"}, {"labels", labels}};
  }
  uint64_t total = 0;
  for (uint64_t c : histogram) total += c;
  // 2nd and 98th percentiles bound the ramp, so a few outliers do not flatten it.
  auto percentile = [&](double p) {
    uint64_t seen = 0;
    for (unsigned bin = 0; bin < histogram.size(); ++bin) {
      seen += histogram[bin];
      if (double(seen) >= p * double(total)) return double(bin * bin_width);
    }
    return double((histogram.size() - 1) * bin_width);
  };
  const double lo = percentile(0.02), hi = std::max(percentile(0.98), lo + 1.0);
  return {{"type", "intensity"},
          {"points",
           {{{"value", lo}, {"color", {0.0, 0.0, 0.0}}, {"extinction", 0.0}},
            {{"value", lo + 0.5 * (hi - lo)}, {"color", {0.9, 0.5, 0.2}}, {"extinction", 0.05}},
            {{"value", hi}, {"color", {1.0, 1.0, 0.9}}, {"extinction", 0.5}}}}};
}

nlohmann::json make_database_metadata(const BuildConfig& config, const BuildReport& report,
                                      const std::string& source_path) {
  const auto& p = config.split;
  nlohmann::json levels = nlohmann::json::array();
  for (const LevelReport& l : report.levels) {
    levels.push_back({{"depth", l.depth},
                      {"nodes", l.nodes},
                      {"stored_bricks", l.stored_bricks},
                      {"cells", l.cells},
                      {"split_cells", l.split_cells}});
  }
  nlohmann::json meta = {
      {"generator", "svx-build"},
      {"source",
       {{"path", source_path},
        {"type", voxel_type_name(report.header.source_type)},
        {"dims", {report.header.dims.x, report.header.dims.y, report.header.dims.z}}}},
      {"build",
       {{"value_kind", value_kind_name(config.value_kind)},
        {"reconstruction", reconstruction_name(config.reconstruction)},
        {"block_width", p.block_width},
        {"overlap", p.overlap},
        {"inner_overlap", config.resolved_inner_overlap()},
        // The overlap each axis used (x, y, z): labels follow the spacing (BuildConfig::
        // construction); the overlap above on every axis otherwise.
        {"axis_overlap", used_overlap(config.construction(true, report.header.spacing))},
        {"inner_axis_overlap", used_overlap(config.construction(false, report.header.spacing))},
        {"brick_size", config.brick_size},
        {"separation_threshold", p.separation_threshold},
        {"max_iterations", p.max_iterations},
        {"solver", solver_name(p.solver)},
        {"min_barycentre_distance", p.min_barycentre_distance}}},
      {"levels", levels},
      {"histogram",
       {{"bins", report.histogram.size()},
        {"bin_width", report.header.value_bits <= 8 ? 1 : 256},
        {"counts", report.histogram}}},
      {"transfer_function",
       default_transfer_function(config.value_kind, report.histogram, report.header.value_bits,
                                 report.label_counts, &report.header)},
  };
  if (config.value_kind == ValueKind::kLabel)
    meta["labels"] = label_set_json(report.header, report.label_counts);
  return meta;
}

}  // namespace svx
