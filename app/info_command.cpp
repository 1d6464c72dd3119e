// `svx info PATH`: what a volume or a database holds. Databases (.svxdb) show the header, each
// level's nodes, bricks, split-voxel fraction and bytes, and the metadata; --verify reads and
// checks every record. A build's work directory (<output>.work/) shows its layout, committed
// units per depth, segments and what a resume would not take. Volumes show format, size, type and
// spacing; --stats reads every voxel.

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <vector>

#include "app/commands.h"
#include "core/error.h"
#include "db/database_reader.h"
#include "io/value_mapping.h"
#include "io/volume_reader.h"
#include "partition/octree_layout.h"
#include "pipeline/work_directory.h"

namespace svx::app {
namespace {

struct InfoOptions {
  std::string path;
  bool verify = false;
  bool stats = false;
  bool json = false;
  VolumeOpenOptions open;
  std::vector<int64_t> dims;
  std::string type;
};

// A work directory (pipeline/work_directory.h): read only, also while a build appends to it.
int work_info(const InfoOptions& o) {
  const WorkDirectory work(o.path);
  const WorkInspection w = work.inspect();
  std::map<int, uint64_t> per_depth;
  for (const WorkInspection::Unit& u : w.units) ++per_depth[u.unit.depth];
  if (o.json) {
    nlohmann::json j = {{"path", o.path},
                        {"work_layout", w.layout},
                        {"readable", w.layout == kWorkLayoutVersion},
                        {"committed_units", w.units.size()},
                        {"duplicates", w.duplicates},
                        {"damage", w.damage}};
    nlohmann::json depths = nlohmann::json::object();
    for (const auto& [depth, n] : per_depth) depths[std::to_string(depth)] = n;
    j["units_per_depth"] = depths;
    nlohmann::json segments = nlohmann::json::array();
    for (const WorkInspection::Segment& s : w.segments) {
      segments.push_back({{"file", s.file},
                          {"rank", s.rank},
                          {"attempt", s.attempt},
                          {"bytes", s.bytes},
                          {"valid_bytes", s.valid_bytes},
                          {"records", s.records}});
    }
    j["segments"] = segments;
    nlohmann::json units = nlohmann::json::array();
    for (const WorkInspection::Unit& u : w.units) {
      units.push_back({{"unit", to_string(u.unit)},
                       {"segment", w.segments[u.segment].file},
                       {"offset", u.offset},
                       {"length", u.length}});
    }
    j["units"] = units;
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("%s: build work directory, layout version %d", o.path.c_str(), w.layout);
  if (w.layout != kWorkLayoutVersion) {
    std::printf(" (this svx reads version %d only: not read; svx-build --restart discards it)\n",
                kWorkLayoutVersion);
    return 0;
  }
  std::printf("\n  committed units  %zu", w.units.size());
  for (const auto& [depth, n] : per_depth)
    std::printf("%sd%d: %llu", depth == per_depth.begin()->first ? " (" : ", ", depth,
                (unsigned long long)n);
  std::printf("%s\n", per_depth.empty() ? "" : ")");
  uint64_t bytes = 0;
  for (const WorkInspection::Segment& s : w.segments) bytes += s.bytes;
  std::printf("  segments         %zu files, %llu bytes\n", w.segments.size(),
              (unsigned long long)bytes);
  if (w.duplicates)
    std::printf("  duplicates       %llu records (ignored)\n", (unsigned long long)w.duplicates);
  for (const std::string& d : w.damage) std::printf("  not taken        %s\n", d.c_str());
  return 0;
}

int database_info(const InfoOptions& o) {
  const DatabaseReader db(o.path);
  const DatabaseHeader& h = db.header();
  const OctreeLayout layout(h.dims, h.block_width, h.brick_size);
  struct Level {
    uint64_t nodes = 0, constant = 0, cells = 0, split = 0;
  };
  std::vector<Level> levels(h.depth_count);
  db.for_each_node([&](const NodeKey& key, const NodeSummary& s) {
    if (key.depth >= levels.size()) return;
    Level& l = levels[key.depth];
    ++l.nodes;
    l.constant += s.is_constant() ? 1 : 0;
    l.cells += uint64_t(layout.cells_in_volume(key).volume());
    l.split += s.split_count;
  });
  const nlohmann::json meta = db.metadata();
  const DatabaseStats stats = o.verify ? db.scan() : DatabaseStats{};

  if (o.json) {
    nlohmann::json j = {{"path", o.path},
                        {"format_version", fmt::format("{}.{}", h.format_major, h.format_minor)},
                        {"dims", {h.dims.x, h.dims.y, h.dims.z}},
                        {"value_kind", value_kind_name(h.value_kind)},
                        {"value_bits", h.value_bits},
                        {"reconstruction", reconstruction_name(h.reconstruction)},
                        {"block_width", h.block_width},
                        {"overlap", h.overlap},
                        {"inner_overlap", h.inner_overlap},
                        {"brick_size", h.brick_size},
                        {"depth_count", h.depth_count},
                        {"file_bytes", std::filesystem::file_size(o.path)},
                        {"metadata", meta}};
    for (std::size_t d = 0; d < levels.size(); ++d) {
      j["levels"].push_back({{"depth", d},
                             {"nodes", levels[d].nodes},
                             {"constant_nodes", levels[d].constant},
                             {"cells", levels[d].cells},
                             {"split_cells", levels[d].split}});
    }
    if (o.verify) {
      j["verify"] = {{"brick_records", stats.brick_records},
                     {"node_records", stats.node_records},
                     {"stored_bytes", stats.stored_bytes},
                     {"uncompressed_bytes", stats.uncompressed_bytes},
                     {"content_crc", fmt::format("{:08x}", stats.content_crc)},
                     {"problems", stats.problems}};
    }
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("%s: svx octree database, format %u.%u, %.2f MB\n", o.path.c_str(), h.format_major,
                h.format_minor, double(std::filesystem::file_size(o.path)) / 1e6);
    std::printf("  volume        %lld × %lld × %lld %s (%s), spacing %g × %g × %g\n",
                (long long)h.dims.x, (long long)h.dims.y, (long long)h.dims.z,
                std::string(voxel_type_name(h.source_type)).c_str(),
                std::string(value_kind_name(h.value_kind)).c_str(), h.spacing[0], h.spacing[1],
                h.spacing[2]);
    if (h.reconstruction == Reconstruction::kSplit) {
      std::printf(
          "  construction  split, N = %u, M = %u (inner levels %u), S = %u, %u-bit values (%u "
          "bytes per split voxel)\n",
          h.block_width, h.overlap, h.inner_overlap, h.brick_size, h.value_bits,
          h.value_bits == 8 ? 6u : 8u);
    } else {
      std::printf("  construction  %s pyramid, G = %u, %u-bit values\n",
                  std::string(reconstruction_name(h.reconstruction)).c_str(), h.brick_size,
                  h.value_bits);
    }
    if (meta.contains("build")) std::printf("  parameters    %s\n", meta["build"].dump().c_str());
    if (meta.contains("labels") && meta["labels"].contains("values")) {
      // The label set the build found (format ≥ 1.2), in the input's own values.
      const nlohmann::json& values = meta["labels"]["values"];
      std::string list;
      for (std::size_t i = 0; i < values.size(); ++i) {
        if (i == 8 && values.size() > 10) {
          list += fmt::format(", … {}", values.back().get<int64_t>());
          break;
        }
        list += fmt::format("{}{}", i ? ", " : "", values[i].get<int64_t>());
      }
      std::printf("  labels        %zu present: %s (voxels per label: --json, metadata.labels)\n",
                  values.size(), list.c_str());
    }
    std::printf("  %-6s %10s %10s %14s %14s %8s\n", "depth", "nodes", "constant", "cells",
                "split cells", "split %");
    for (std::size_t d = 0; d < levels.size(); ++d) {
      const Level& l = levels[d];
      std::printf("  %-6zu %10llu %10llu %14llu %14llu %7.2f%%\n", d, (unsigned long long)l.nodes,
                  (unsigned long long)l.constant, (unsigned long long)l.cells,
                  (unsigned long long)l.split,
                  l.cells ? 100.0 * double(l.split) / double(l.cells) : 0.0);
    }
    if (o.verify) {
      std::printf(
          "  verify        %llu brick records, %llu node records, %.2f MB stored, "
          "%.2f MB uncompressed (%.1f×)\n",
          (unsigned long long)stats.brick_records, (unsigned long long)stats.node_records,
          double(stats.stored_bytes) / 1e6, double(stats.uncompressed_bytes) / 1e6,
          stats.stored_bytes ? double(stats.uncompressed_bytes) / double(stats.stored_bytes) : 0.0);
      std::printf("  content CRC   %08x (all records but the header)\n", stats.content_crc);
      for (const std::string& p : stats.problems) std::printf("  problem       %s\n", p.c_str());
      std::printf("  verify        %s\n",
                  stats.problems.empty() ? "every record is sound" : "FAILED");
    }
    // Equal content need not mean equal file bytes (Berkeley DB page layout: docs/FORMAT.md §2.1).
    std::printf(
        "  compare       svx diff %s OTHER (first differing record) or --verify's content "
        "CRC; equal content has equal file bytes only when the same build wrote both\n",
        o.path.c_str());
  }
  return stats.problems.empty() ? 0 : 1;
}

int volume_info(const InfoOptions& o) {
  const auto reader = open_volume(o.path, o.open);
  const VolumeInfo& v = reader->info();
  for (const std::string& w : v.warnings) std::fprintf(stderr, "svx: warning: %s\n", w.c_str());
  nlohmann::json j = {{"path", v.path},
                      {"format", v.format},
                      {"dims", {v.dims.x, v.dims.y, v.dims.z}},
                      {"type", voxel_type_name(v.type)},
                      {"byte_order", byte_order_name(v.byte_order)},
                      {"spacing", v.spacing},
                      {"compressed", v.compressed},
                      {"voxels", v.dims.product()}};
  for (const auto& [key, value] : v.details) j["details"][key] = value;
  if (o.stats) {
    // One z-slice at a time: bounded memory whatever the volume size.
    const std::size_t slice = std::size_t(v.dims.x) * std::size_t(v.dims.y);
    std::vector<std::byte> raw(slice * voxel_type_size(v.type));
    // f32 volumes are summarised in their own values (NaN voxels counted apart); integer
    // volumes through their sample mapping (i16 is offset by 32768 and mapped back).
    const bool is_float = v.type == VoxelType::kF32;
    const ValueMapping mapping = ValueMapping::for_type(
        v.type, is_float ? std::optional(std::pair{0.0f, 1.0f}) : std::nullopt, 16);
    std::vector<uint16_t> samples(slice);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo, sum = 0;
    uint64_t counted = 0, nan = 0;
    for (int64_t z = 0; z < v.dims.z; ++z) {
      reader->read_box(Box3{{0, 0, z}, {v.dims.x, v.dims.y, z + 1}}, raw);
      auto add = [&](double value) {
        lo = std::min(lo, value);
        hi = std::max(hi, value);
        sum += value;
        ++counted;
      };
      if (is_float) {
        const float* f = reinterpret_cast<const float*>(raw.data());
        for (std::size_t i = 0; i < slice; ++i) std::isnan(f[i]) ? void(++nan) : add(double(f[i]));
      } else {
        map_to_samples(mapping, raw, samples);
        for (uint16_t s : samples) add(mapping.offset + mapping.scale * s);
      }
    }
    reader->verify();  // compressed data: the check values, now that every byte was decoded
    // No value but NaN: no minimum, maximum or mean (null in JSON), not ±inf.
    j["stats"] = {{"min", counted ? nlohmann::json(lo) : nlohmann::json()},
                  {"max", counted ? nlohmann::json(hi) : nlohmann::json()},
                  {"mean", counted ? nlohmann::json(sum / double(counted)) : nlohmann::json()},
                  {"nan_voxels", nan}};
  }
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("%s: %s volume%s\n", v.path.c_str(), v.format.c_str(),
              v.compressed ? " (compressed)" : "");
  std::printf("  dims     %lld × %lld × %lld (%lld voxels)\n", (long long)v.dims.x,
              (long long)v.dims.y, (long long)v.dims.z, (long long)v.dims.product());
  std::printf("  type     %s, %s-endian\n", std::string(voxel_type_name(v.type)).c_str(),
              std::string(byte_order_name(v.byte_order)).c_str());
  std::printf("  spacing  %g × %g × %g\n", v.spacing[0], v.spacing[1], v.spacing[2]);
  for (const auto& [key, value] : v.details) {
    std::printf("  %-8s %s\n", key.c_str(), value.c_str());
  }
  if (o.stats && j["stats"]["min"].is_null()) {
    std::printf("  values   none: all %llu voxels are NaN\n",
                (unsigned long long)j["stats"]["nan_voxels"].get<uint64_t>());
  } else if (o.stats) {
    std::printf(
        "  values   min %g, max %g, mean %.3f%s\n", j["stats"]["min"].get<double>(),
        j["stats"]["max"].get<double>(), j["stats"]["mean"].get<double>(),
        j["stats"]["nan_voxels"].get<uint64_t>()
            ? fmt::format(", {} NaN voxels", j["stats"]["nan_voxels"].get<uint64_t>()).c_str()
            : "");
  }
  return 0;
}

}  // namespace

void register_info_command(CLI::App& app) {
  auto o = std::make_shared<InfoOptions>();
  CLI::App* cmd = app.add_subcommand(
      "info", "describe a volume, an octree database (.svxdb) or a build's work directory");
  cmd->add_option("path", o->path, "volume file, .svxdb database or <output>.work directory")
      ->required();
  cmd->add_flag("--verify", o->verify, "database: read and check every record");
  cmd->add_flag("--stats", o->stats, "volume: read every voxel for min / max / mean");
  cmd->add_flag("--json", o->json, "print JSON");
  cmd->add_option("--dims", o->dims, "raw volume: X,Y,Z")->delimiter(',')->expected(3);
  cmd->add_option("--type", o->type, "raw volume: u8 | u16 | i16 | f32");
  cmd->add_option("--dataset", o->open.hdf5_dataset, "HDF5 dataset path");
  cmd->callback([o] {
    if (!o->dims.empty()) o->open.dims = Index3{o->dims[0], o->dims[1], o->dims[2]};
    if (!o->type.empty()) {
      o->open.type = parse_voxel_type(o->type, "--type");
    }
    const bool database = std::filesystem::path(o->path).extension() == ".svxdb";
    const bool work = std::filesystem::is_directory(o->path) &&
                      std::filesystem::exists(std::filesystem::path(o->path) / "plan.json");
    const int rc = work ? work_info(*o) : database ? database_info(*o) : volume_info(*o);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace svx::app
