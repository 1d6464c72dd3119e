// `svx-build`: volume → split-voxel octree database. Reads the input a brick layer at a time,
// builds leaves and inner levels (pipeline/octree_builder.h), writes metadata and commits the
// database atomically. A TOML job file (--config) gives defaults; flags override it.

#include <fmt/format.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/error.h"
#include "io/database_writer.h"
#include "io/volume_reader.h"
#include "merge/database_metadata.h"
#include "pipeline/build_job.h"
#include "pipeline/octree_builder.h"

namespace {

struct Overrides {
  std::string config, input, output, kind, solver, type, byte_order, dataset, summary_json;
  std::optional<int> block_width, overlap, brick_size, iterations, threads, f32_bits;
  std::optional<double> threshold, min_barycentre_distance;
  std::optional<uint64_t> header_bytes;
  std::vector<int64_t> dims;
  std::vector<float> f32_range;
  bool overwrite = false, quiet = false;
};

svx::BuildJob make_job(const Overrides& o) {
  svx::BuildJob job = o.config.empty() ? svx::BuildJob{} : svx::load_build_job(o.config);
  svx::BuildConfig& c = job.config;
  if (!o.input.empty()) job.input = o.input;
  if (!o.output.empty()) job.output = o.output;
  if (!o.kind.empty()) {
    const auto kind = svx::parse_value_kind(o.kind);
    if (!kind) throw svx::InputError("--kind " + o.kind + ": expected label or intensity");
    c.value_kind = *kind;
  }
  if (!o.solver.empty()) {
    if (o.solver != "lloyd" && o.solver != "exact") {
      throw svx::InputError("--solver " + o.solver + ": expected lloyd or exact");
    }
    c.split.solver = o.solver == "exact" ? svx::TwoMeansSolver::kExact : svx::TwoMeansSolver::kLloyd;
  }
  if (o.block_width) c.split.block_width = *o.block_width;
  if (o.overlap) c.split.overlap = *o.overlap;
  if (o.brick_size) c.brick_size = *o.brick_size;
  if (o.iterations) c.split.max_iterations = *o.iterations;
  if (o.threshold) c.split.separation_threshold = *o.threshold;
  if (o.min_barycentre_distance) c.split.min_barycentre_distance = *o.min_barycentre_distance;
  if (o.f32_bits) c.f32_bits = *o.f32_bits;
  if (!o.f32_range.empty()) c.f32_range = std::pair{o.f32_range[0], o.f32_range[1]};
  svx::VolumeOpenOptions& open = job.open_options;
  if (!o.dims.empty()) open.dims = svx::Index3{o.dims[0], o.dims[1], o.dims[2]};
  if (!o.type.empty()) {
    open.type = svx::parse_voxel_type(o.type);
    if (!open.type) throw svx::InputError("--type " + o.type + ": expected u8, u16, i16 or f32");
  }
  if (!o.byte_order.empty()) {
    if (o.byte_order != "little" && o.byte_order != "big") {
      throw svx::InputError("--byte-order " + o.byte_order + ": expected little or big");
    }
    open.byte_order = o.byte_order == "big" ? svx::ByteOrder::kBig : svx::ByteOrder::kLittle;
  }
  if (o.header_bytes) open.header_bytes = *o.header_bytes;
  if (!o.dataset.empty()) open.hdf5_dataset = o.dataset;
  if (job.input.empty()) throw svx::InputError("no input volume: give INPUT or 'input' in --config");
  if (job.output.empty()) throw svx::InputError("no output database: give -o or 'output' in --config");
  return job;
}

nlohmann::json summary_json(const svx::BuildReport& r, const std::filesystem::path& output) {
  uint64_t cells = 0, split = 0, bricks = 0;
  for (const auto& l : r.levels) {
    cells += l.cells;
    split += l.split_cells;
    bricks += l.stored_bricks;
  }
  const auto& leaf = r.levels.back();
  return {{"output", output.string()},
          {"seconds", r.seconds},
          {"voxels", r.voxels},
          {"mvoxels_per_second", double(r.voxels) / r.seconds / 1e6},
          {"input_bytes", r.input_bytes},
          {"output_bytes", std::filesystem::file_size(output)},
          {"depth_count", r.levels.size()},
          {"stored_bricks", bricks},
          {"leaf_split_fraction", leaf.cells ? double(leaf.split_cells) / double(leaf.cells) : 0.0},
          {"split_fraction", cells ? double(split) / double(cells) : 0.0}};
}

int run(const Overrides& o) {
  const svx::BuildJob job = make_job(o);
  std::optional<tbb::global_control> threads;
  if (o.threads) threads.emplace(tbb::global_control::max_allowed_parallelism, std::size_t(*o.threads));

  const auto reader = svx::open_volume(job.input, job.open_options);
  const svx::VolumeInfo& info = reader->info();
  if (!o.quiet) {
    std::fprintf(stderr, "svx-build: %s: %s %lld×%lld×%lld %s\n", job.input.c_str(),
                 info.format.c_str(), (long long)info.dims.x, (long long)info.dims.y,
                 (long long)info.dims.z, std::string(svx::voxel_type_name(info.type)).c_str());
  }
  if (job.output.has_parent_path()) std::filesystem::create_directories(job.output.parent_path());
  svx::DatabaseWriter database(job.output, svx::make_database_header(info, job.config), o.overwrite);
  const bool tty = isatty(STDERR_FILENO) != 0;
  auto progress = [&](int depth, int64_t done, int64_t total) {
    if (o.quiet) return;
    if (tty) {
      std::fprintf(stderr, "\r  depth %d: brick layer %lld/%lld", depth, (long long)done,
                   (long long)total);
      if (done == total) std::fprintf(stderr, "\n");
    } else if (done == total) {
      std::fprintf(stderr, "  depth %d: %lld brick layers done\n", depth, (long long)total);
    }
  };
  const svx::BuildReport report = svx::build_octree(*reader, job.config, database, progress);
  database.put_metadata(svx::make_database_metadata(job.config, report, job.input));
  database.commit();

  const nlohmann::json summary = summary_json(report, job.output);
  if (!o.quiet) {
    std::printf("svx-build: wrote %s: %zu levels, %llu bricks, %.1f%% split voxels at the leaves, "
                "%.2f MB in, %.2f MB out, %.2f s, %.1f Mvoxel/s\n",
                job.output.c_str(), report.levels.size(),
                (unsigned long long)summary["stored_bricks"].get<uint64_t>(),
                100.0 * summary["leaf_split_fraction"].get<double>(), double(report.input_bytes) / 1e6,
                double(summary["output_bytes"].get<uint64_t>()) / 1e6, report.seconds,
                summary["mvoxels_per_second"].get<double>());
  }
  if (!o.summary_json.empty()) {
    std::ofstream out(o.summary_json);
    out << summary.dump(2) << "\n";
    if (!out) throw svx::IoError(svx::describe(o.summary_json, "cannot write the summary"));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"svx-build: build a split-voxel octree database from a volume"};
  Overrides o;
  app.add_option("input", o.input, "input volume (raw, NRRD, NIfTI, MetaImage, HDF5 file.h5:/dataset)");
  app.add_option("-c,--config", o.config, "TOML build job (configs/*.toml); flags override it")
      ->check(CLI::ExistingFile);
  app.add_option("-o,--output", o.output, "output database (.svxdb)");
  app.add_option("--kind", o.kind, "label | intensity");
  app.add_option("--block-width", o.block_width, "N: voxels per split-voxel edge (2 or 4)");
  app.add_option("--overlap", o.overlap, "M: overlap layers (0..2)");
  app.add_option("--brick-size", o.brick_size, "S: split voxels per brick edge");
  app.add_option("--threshold", o.threshold, "separation threshold of the 2-means (sample units)");
  app.add_option("--iterations", o.iterations, "Lloyd iteration cap");
  app.add_option("--solver", o.solver, "lloyd | exact");
  app.add_option("--min-barycentre-distance", o.min_barycentre_distance, "voxels");
  app.add_option("--dims", o.dims, "raw input: X,Y,Z")->delimiter(',')->expected(3);
  app.add_option("--type", o.type, "raw input: u8 | u16 | i16 | f32");
  app.add_option("--byte-order", o.byte_order, "raw input: little | big");
  app.add_option("--header-bytes", o.header_bytes, "raw input: bytes before the data");
  app.add_option("--dataset", o.dataset, "HDF5 dataset path");
  app.add_option("--f32-range", o.f32_range, "f32 input: LO,HI mapped onto the samples")
      ->delimiter(',')->expected(2);
  app.add_option("--f32-bits", o.f32_bits, "f32 input: sample width, 8 or 16");
  app.add_option("--threads", o.threads, "worker threads (default: all cores)");
  app.add_option("--summary-json", o.summary_json, "also write the final summary as JSON");
  app.add_flag("--overwrite", o.overwrite, "replace an existing output database");
  app.add_flag("-q,--quiet", o.quiet, "print nothing but errors");
  try {
    app.parse(argc, argv);
    return run(o);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const svx::Error& e) {
    std::fprintf(stderr, "svx-build: error: %s\n", e.what());
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    std::fprintf(stderr, "svx-build: error: %s\n", e.what());
    return 1;
  }
}
