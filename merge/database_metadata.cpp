#include "merge/database_metadata.h"

#include <cmath>

#include "core/voxel_type.h"

namespace svx {
namespace {

// Evenly spread hues (golden angle), fixed saturation and value: distinct, deterministic.
std::array<double, 3> label_colour(unsigned label) {
  const double hue = std::fmod(double(label) * 137.50776405, 360.0) / 60.0;
  const double c = 0.85 * 0.9, x = c * (1.0 - std::fabs(std::fmod(hue, 2.0) - 1.0)), m = 0.85 - c;
  const int sector = int(hue);
  std::array<double, 3> rgb{};
  switch (sector) {
    case 0: rgb = {c, x, 0}; break;
    case 1: rgb = {x, c, 0}; break;
    case 2: rgb = {0, c, x}; break;
    case 3: rgb = {0, x, c}; break;
    case 4: rgb = {x, 0, c}; break;
    default: rgb = {c, 0, x}; break;
  }
  return {rgb[0] + m, rgb[1] + m, rgb[2] + m};
}

}  // namespace

nlohmann::json default_transfer_function(ValueKind kind, const std::vector<uint64_t>& histogram,
                                         int value_bits) {
  const unsigned bin_width = value_bits <= 8 ? 1u : 256u;
  if (kind == ValueKind::kLabel) {
    nlohmann::json labels = nlohmann::json::array();
    for (unsigned bin = 0; bin < histogram.size(); ++bin) {
      if (histogram[bin] == 0) continue;
      // 16-bit labels are listed by their histogram bin's first label.
      const unsigned label = bin * bin_width;
      const auto rgb = label_colour(label);
      labels.push_back({{"value", label},
                        {"color", {rgb[0], rgb[1], rgb[2]}},
                        {"opacity", label == 0 ? 0.0 : 1.0}});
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
  return {
      {"generator", "svx-build"},
      {"source", {{"path", source_path},
                  {"type", voxel_type_name(report.header.source_type)},
                  {"dims", {report.header.dims.x, report.header.dims.y, report.header.dims.z}}}},
      {"build",
       {{"value_kind", value_kind_name(config.value_kind)},
        {"reconstruction", reconstruction_name(config.reconstruction)},
        {"block_width", p.block_width},
        {"overlap", p.overlap},
        {"inner_overlap", config.inner_overlap},
        {"brick_size", config.brick_size},
        {"separation_threshold", p.separation_threshold},
        {"max_iterations", p.max_iterations},
        {"solver", p.solver == TwoMeansSolver::kExact ? "exact" : "lloyd"},
        {"min_barycentre_distance", p.min_barycentre_distance}}},
      {"levels", levels},
      {"histogram", {{"bins", report.histogram.size()},
                     {"bin_width", report.header.value_bits <= 8 ? 1 : 256},
                     {"counts", report.histogram}}},
      {"transfer_function",
       default_transfer_function(config.value_kind, report.histogram, report.header.value_bits)},
  };
}

}  // namespace svx
