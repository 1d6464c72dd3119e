// `svx-build`: volume → split-voxel octree database, on any number of MPI ranks (or none: it
// also runs without mpirun). The build driver (merge/build_driver.h) runs the levels from the
// leaves up, every rank claiming work units from a shared queue; rank 0 then assembles the
// database and commits it atomically. Every unit is checkpointed in "<output>.work/": rerunning
// the same command after a crash resumes. A TOML job file (--config) gives defaults; flags
// override it.

#include <fmt/format.h>
#include <malloc.h>
#include <sys/resource.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "app/progress_bar.h"
#include "core/error.h"
#include "core/exit_codes.h"
#include "core/split_names.h"
#include "io/value_kind_guess.h"
#include "merge/build_driver.h"
#include "pipeline/build_input.h"
#include "pipeline/build_job.h"
#include "pipeline/mpi_transport.h"

namespace {

struct Overrides {
  std::string config, input, output, kind, solver, type, byte_order, dataset, summary_json;
  std::string reconstruction, memory_limit;
  std::string construction, inner_construction, inner_resample, inner_values;
  std::optional<int> block_width, overlap, inner_overlap, brick_size, iterations, threads, f32_bits;
  std::optional<double> threshold, min_barycentre_distance, margin;
  std::optional<uint64_t> header_bytes;
  std::vector<int64_t> dims;
  std::vector<float> f32_range;
  bool overwrite = false, quiet = false, restart = false, merge_only = false, keep_work = false;
  bool no_merge = false;
};

// "512M", "2G", "1.5GiB", "100000" (bytes).
uint64_t parse_bytes(const std::string& text) {
  std::size_t used = 0;
  double value = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  std::string unit = text.substr(used);
  if (!unit.empty() && (unit.back() == 'B' || unit.back() == 'b')) unit.pop_back();
  if (!unit.empty() && unit.back() == 'i') unit.pop_back();
  const double scale = unit.empty()                 ? 1.0
                       : unit == "K" || unit == "k" ? 1024.0
                       : unit == "M" || unit == "m" ? 1048576.0
                       : unit == "G" || unit == "g" ? 1073741824.0
                       : unit == "T" || unit == "t" ? 1099511627776.0
                                                    : -1.0;
  if (used == 0 || scale < 0 || !(value > 0)) {
    throw svx::InputError("--memory-limit " + text + ": expected a size such as 512M or 2G");
  }
  return uint64_t(value * scale);
}

svx::BuildJob make_job(const Overrides& o) {
  svx::BuildJob job = o.config.empty() ? svx::BuildJob{} : svx::load_build_job(o.config);
  svx::BuildConfig& c = job.config;
  if (!o.input.empty()) job.input = o.input;
  if (!o.output.empty()) job.output = o.output;
  if (o.kind == "auto") {
    job.value_kind_given = false;
  } else if (!o.kind.empty()) {
    c.value_kind = *svx::parse_value_kind_or_auto(o.kind, "--kind");
    job.value_kind_given = true;
  }
  if (!o.reconstruction.empty())
    c.reconstruction = svx::parse_reconstruction(o.reconstruction, "--reconstruction");
  if (!o.solver.empty()) c.split.solver = svx::parse_solver(o.solver, "--solver");
  if (!o.construction.empty())
    c.split.set_choice(svx::parse_split_choice(o.construction, "--construction"));
  if (!o.inner_construction.empty())
    c.split.inner_choice = svx::parse_split_choice(o.inner_construction, "--inner-construction");
  if (!o.inner_resample.empty())
    c.split.inner_resample = svx::parse_inner_resample(o.inner_resample, "--inner-resample");
  if (!o.inner_values.empty())
    c.split.inner_side_values = svx::parse_split_values(o.inner_values, "--inner-values");
  if (o.margin) c.split.split_margin = *o.margin;
  if (o.block_width) c.split.block_width = *o.block_width;
  if (o.overlap) c.split.overlap = *o.overlap;
  if (o.inner_overlap) c.inner_overlap = *o.inner_overlap;
  if (o.brick_size) c.brick_size = *o.brick_size;
  if (o.iterations) c.split.max_iterations = *o.iterations;
  if (o.threshold) c.split.separation_threshold = *o.threshold;
  if (o.min_barycentre_distance) c.split.min_barycentre_distance = *o.min_barycentre_distance;
  if (o.f32_bits) c.f32_bits = *o.f32_bits;
  if (!o.f32_range.empty()) c.f32_range = std::pair{o.f32_range[0], o.f32_range[1]};
  svx::VolumeOpenOptions& open = job.open_options;
  if (!o.dims.empty()) open.dims = svx::Index3{o.dims[0], o.dims[1], o.dims[2]};
  if (!o.type.empty()) open.type = svx::parse_voxel_type(o.type, "--type");
  if (!o.byte_order.empty()) open.byte_order = svx::parse_byte_order(o.byte_order, "--byte-order");
  if (o.header_bytes) open.header_bytes = *o.header_bytes;
  if (!o.dataset.empty()) open.hdf5_dataset = o.dataset;
  if (job.input.empty())
    throw svx::InputError("no input volume: give INPUT or 'input' in --config");
  if (job.output.empty())
    throw svx::InputError("no output database: give -o or 'output' in --config");
  return job;
}

nlohmann::json summary_json(const svx::BuildReport& r, const std::filesystem::path& output,
                            uint64_t memory_limit) {
  uint64_t cells = 0, split = 0, bricks = 0;
  for (const auto& l : r.levels) {
    cells += l.cells;
    split += l.split_cells;
    bricks += l.stored_bricks;
  }
  const auto& leaf = r.levels.back();
  nlohmann::json rss = nlohmann::json::array(), busy = nlohmann::json::array(),
                 wait = nlohmann::json::array(), read = nlohmann::json::array(),
                 storage = nlohmann::json::array(), own = nlohmann::json::array(),
                 ratio = nlohmann::json::array(), built = nlohmann::json::array(),
                 directory_refreshes = nlohmann::json::array(),
                 segment_refreshes = nlohmann::json::array();
  uint64_t built_units = 0, resumed_units = 0;
  double busiest = 0, least_busy = 1e300;
  for (const svx::RankReport& k : r.ranks) {
    rss.push_back(k.peak_rss_mib);
    busy.push_back(k.busy_seconds);
    wait.push_back(k.wait_seconds);
    read.push_back(k.input_read_bytes);
    storage.push_back(k.input_storage_bytes);
    own.push_back(k.own_input_bytes);
    ratio.push_back(k.own_input_bytes ? double(k.input_read_bytes) / double(k.own_input_bytes)
                                      : 0.0);
    built.push_back(k.units_built);
    directory_refreshes.push_back(k.directory_refreshes);
    segment_refreshes.push_back(k.segment_refreshes);
    built_units += k.units_built;
    resumed_units += k.units_skipped;
    busiest = std::max(busiest, k.busy_seconds);
    least_busy = std::min(least_busy, k.busy_seconds);
  }
  return {{"output", output.string()},
          {"ranks", r.ranks.size()},
          {"seconds", r.seconds},
          {"voxels", r.voxels},
          {"mvoxels_per_second", double(r.voxels) / r.seconds / 1e6},
          {"input_bytes", r.input_bytes},
          {"output_bytes", r.output_bytes},
          {"depth_count", r.levels.size()},
          {"stored_bricks", bricks},
          {"leaf_split_fraction", leaf.cells ? double(leaf.split_cells) / double(leaf.cells) : 0.0},
          {"split_fraction", cells ? double(split) / double(cells) : 0.0},
          {"memory_limit_mib", double(memory_limit) / 1048576.0},
          {"peak_rss_mib", rss},
          {"units_built", built_units},
          {"units_resumed", resumed_units},
          {"rank_units_built", built},
          {"rank_balance", busiest > 0 ? least_busy / busiest : 1.0},
          {"rank_directory_refreshes", directory_refreshes},
          {"rank_segment_refreshes", segment_refreshes},
          {"input_read_bytes", read},
          {"input_storage_bytes", storage},
          {"own_input_bytes", own},
          {"input_read_ratio", ratio},
          {"work_files", r.work_files},
          {"work_bytes", r.work_bytes},
          {"phase_seconds",
           {{"levels", r.level_seconds},
            {"rank_busy", busy},
            {"rank_wait", wait},
            {"assembly", r.assembly_seconds}}},
          {"assembly_threads", r.assembly_threads}};
}

// Fault injection for the checkpoint tests: SIGKILL this process after it committed N units.
uint64_t kill_after_units() {
  const char* v = std::getenv("SVX_TEST_KILL_AFTER_UNITS");
  return v ? std::strtoull(v, nullptr, 10) : 0;
}

// For the tests that kill a rank from outside at a chosen unit count: a pause after each unit
// built, so that their poll (an `svx info` every 20 ms) sees the count before the build outruns it.
std::chrono::milliseconds unit_delay() {
  const char* v = std::getenv("SVX_TEST_UNIT_DELAY_MS");
  return std::chrono::milliseconds(v ? std::strtoull(v, nullptr, 10) : 0);
}

// What every rank sets up before any work: the job, its input and the kind of its values.
struct Setup {
  explicit Setup(const Overrides& o)
      : job(make_job(o)),
        memory_limit(bytes_or_zero(o.memory_limit.empty() ? job.memory_limit : o.memory_limit)),
        reader(svx::open_build_input(job.input, job.open_options)),
        kind_reason(resolve_kind(o, job, *reader)) {}
  static uint64_t bytes_or_zero(const std::string& text) {
    return text.empty() ? 0 : parse_bytes(text);
  }
  // Labels or intensities: as given, else guessed from the input (every rank guesses alike).
  // Returns why, for the log.
  static std::string resolve_kind(const Overrides& o, svx::BuildJob& job,
                                  const svx::VolumeReader& reader) {
    if (job.value_kind_given) return o.kind.empty() ? "[build] kind in " + o.config : "--kind";
    const svx::ValueKindGuess guess = svx::guess_value_kind(reader);
    job.config.value_kind = guess.kind;
    return "guessed: " + guess.reason + "; --kind overrides";
  }
  svx::BuildJob job;
  uint64_t memory_limit;
  std::unique_ptr<svx::VolumeReader> reader;
  std::string kind_reason;
};

// A set-up error (missing input, bad option) is the same on every rank: they agree on it (rank
// 0's, else the first failing rank's) and all throw BuildRefused, so that the job ends with one
// line, not with MPI_Abort's screen of text. A rank with a different error prints its own.
void agree_on_setup_error(svx::Transport& transport, const std::string& mine) {
  const std::vector<double> failed =
      transport.gather(mine.empty() ? -1.0 : double(transport.rank()));
  std::string verdict;
  if (transport.root()) {
    verdict = mine;
    for (std::size_t r = 0; r < failed.size() && verdict.empty(); ++r) {
      if (failed[r] >= 0) verdict = fmt::format("rank {} could not start (its error is above)", r);
    }
  }
  verdict = transport.broadcast(verdict);
  if (verdict.empty()) return;
  if (!transport.root() && !mine.empty() && mine != verdict) {
    std::fprintf(stderr, "svx-build: rank %d: error: %s\n", transport.rank(), mine.c_str());
    std::fflush(stderr);
  }
  throw svx::BuildRefused(verdict);
}

int run(const Overrides& o, svx::Transport& transport) {
  const bool root = transport.root();
  std::unique_ptr<Setup> setup;
  std::string setup_error;
  try {
    setup = std::make_unique<Setup>(o);
  } catch (const svx::Error& e) {
    setup_error = e.what();
  }
  agree_on_setup_error(transport, setup_error);
  const svx::BuildJob& job = setup->job;
  const uint64_t memory_limit = setup->memory_limit;
  const svx::VolumeReader* reader = setup->reader.get();
  const svx::VolumeInfo& info = reader->info();

  svx::BuildRun build;
  build.input = job.input;
  build.output = job.output;
  build.memory_limit = memory_limit;
  build.threads = o.threads.value_or(0);
  build.overwrite = o.overwrite;
  build.restart = o.restart;
  build.merge_only = o.merge_only;
  build.keep_work = o.keep_work;
  build.leaves_only = o.no_merge;
  build.on_warning = [&](const std::string& note) {
    if (!o.quiet) std::fprintf(stderr, "svx-build: warning: %s\n", note.c_str());
  };
  std::optional<svx::app::ProgressBar> bar;
  build.on_start = [&](const svx::BuildPlan& plan, std::size_t found_units) {
    if (!o.quiet) {
      std::fprintf(
          stderr, "svx-build: %s: %s %lld×%lld×%lld %s on %d rank%s, %lld-node units%s\n",
          job.input.c_str(), info.format.c_str(), (long long)info.dims.x, (long long)info.dims.y,
          (long long)info.dims.z, std::string(svx::voxel_type_name(info.type)).c_str(),
          transport.size(), transport.size() == 1 ? "" : "s", (long long)plan.tile_width(),
          found_units ? fmt::format(", resuming: {} units already committed", found_units).c_str()
                      : "");
      std::fprintf(stderr, "svx-build: value kind %s (%s)\n",
                   std::string(svx::value_kind_name(job.config.value_kind)).c_str(),
                   setup->kind_reason.c_str());
    }
    bar.emplace(plan.total_work(), !o.quiet, isatty(STDERR_FILENO) != 0);
  };
  build.progress = [&](uint64_t done, uint64_t resumed, uint64_t) {
    if (bar) bar->update(done, resumed);
  };
  uint64_t built_units = 0;
  const uint64_t kill_after = kill_after_units();
  const std::chrono::milliseconds delay = unit_delay();
  build.after_unit = [&](const svx::WorkUnit&, bool skipped) {
    if (!skipped && kill_after && ++built_units == kill_after) std::raise(SIGKILL);
    if (!skipped && delay.count() > 0) std::this_thread::sleep_for(delay);
  };
  svx::BuildReport report = svx::run_build(*reader, job.config, build, transport);
  if (!root) return 0;
  if (bar) bar->finish();

  if (o.no_merge) {  // the leaf units stay committed for a later --merge-only (or a resume)
    if (!o.quiet) {
      uint64_t built = 0;
      for (const svx::RankReport& r : report.ranks) built += r.units_built;
      std::fprintf(stderr,
                   "svx-build: stopped before the merge (--no-merge): %llu units built (the leaf "
                   "level), in %s.work\n",
                   (unsigned long long)built, job.output.c_str());
    }
    return 0;
  }
  nlohmann::json summary = summary_json(report, job.output, memory_limit);
  if (!o.quiet) {
    std::printf(
        "svx-build: wrote %s: %zu levels, %llu bricks, %.1f%% split voxels at the leaves, "
        "%.2f MB in, %.2f MB out, %.2f s, %.1f Mvoxel/s, peak RSS %.0f MiB (rank 0)\n",
        job.output.c_str(), report.levels.size(),
        (unsigned long long)summary["stored_bricks"].get<uint64_t>(),
        100.0 * summary["leaf_split_fraction"].get<double>(), double(report.input_bytes) / 1e6,
        double(report.output_bytes) / 1e6, report.seconds,
        summary["mvoxels_per_second"].get<double>(), report.ranks[0].peak_rss_mib);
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
  // Bricks and unit buffers are a few hundred KiB to tens of MiB, allocated and freed per node:
  // serve them from the heap rather than fresh mmaps (page faults, TLB shootdowns).
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);  // and keep freed pages instead of faulting them in again
  std::optional<svx::MpiSession> mpi;
  try {
    mpi.emplace(argc, argv);
  } catch (const svx::Error& e) {
    std::fprintf(stderr, "svx-build: error: %s\n", e.what());
    return svx::exit_code::kError;
  }
  CLI::App app{"svx-build: build a split-voxel octree database from a volume"};
  Overrides o;
  app.add_option(
      "input", o.input,
      "input volume (raw, NRRD, NIfTI, MetaImage, HDF5 file.h5:/dataset), or a synthetic "
      "scene evaluated on the fly: synth:SCENE.toml or "
      "synth:preset=NAME:dims=N|XxYxZ[:kind=label|intensity][:type=u8|u16]");
  app.add_option("-c,--config", o.config, "TOML build job (configs/*.toml); flags override it")
      ->check(CLI::ExistingFile);
  app.add_option("-o,--output", o.output, "output database (.svxdb)");
  app.add_option("--kind", o.kind,
                 "label | intensity | auto (default: guessed from the input, and printed)");
  app.add_option("--block-width", o.block_width, "N: voxels per split-voxel edge (2 or 4)");
  app.add_option("--overlap", o.overlap, "M: overlap layers of the leaves (0..2)");
  app.add_option("--inner-overlap", o.inner_overlap,
                 "M of the inner levels (0..2; default: 2 for intensities, 0 for labels)");
  app.add_option("--brick-size", o.brick_size, "S: split voxels per brick edge");
  app.add_option("--threshold", o.threshold, "separation threshold of the 2-means (sample units)");
  app.add_option("--iterations", o.iterations, "Lloyd iteration cap");
  app.add_option("--solver", o.solver, "lloyd | exact");
  app.add_option("--min-barycentre-distance", o.min_barycentre_distance, "voxels");
  app.add_option("--construction", o.construction,
                 "intensities: error (default: fitted to the block's own samples) | threshold "
                 "(the paper's rule, at every level)");
  app.add_option("--inner-construction", o.inner_construction,
                 "the inner levels': error | threshold");
  app.add_option("--margin", o.margin,
                 "error construction: required relative error reduction over uniform");
  app.add_option("--inner-resample", o.inner_resample, "intensities: mean (default) | dominant");
  app.add_option("--inner-values", o.inner_values,
                 "error construction, inner levels: median (default) | mean");
  app.add_option("--dims", o.dims, "raw input: X,Y,Z")->delimiter(',')->expected(3);
  app.add_option("--type", o.type, "raw input: u8 | u16 | i16 | f32");
  app.add_option("--byte-order", o.byte_order, "raw input: little | big");
  app.add_option("--header-bytes", o.header_bytes, "raw input: bytes before the data");
  app.add_option("--dataset", o.dataset, "HDF5 dataset path");
  app.add_option("--f32-range", o.f32_range, "f32 input: LO,HI mapped onto the samples")
      ->delimiter(',')
      ->expected(2);
  app.add_option("--f32-bits", o.f32_bits, "f32 input: sample width, 8 or 16");
  app.add_option("--threads", o.threads,
                 "worker threads per rank (default: the cores it may run on); the assembly "
                 "takes the threads of every rank on rank 0's node");
  app.add_option("--summary-json", o.summary_json, "also write the final summary as JSON");
  app.add_option("--reconstruction", o.reconstruction,
                 "split (default) | nearest | linear (baseline pyramids)");
  app.add_option("--memory-limit", o.memory_limit,
                 "per-rank budget for work-unit buffers, e.g. 512M, 2G");
  app.add_flag("--restart", o.restart, "discard the checkpoints of a different earlier build");
  app.add_flag("--merge-only", o.merge_only,
               "only the merge: top levels and the database from committed units");
  app.add_flag("--no-merge", o.no_merge,
               "stop after the leaf units: no inner levels, no database (then --merge-only)")
      ->excludes("--merge-only");
  app.add_flag("--keep-work", o.keep_work, "keep <output>.work/ after the database is committed");
  app.add_flag("--overwrite", o.overwrite, "replace an existing output database");
  app.add_flag("-q,--quiet", o.quiet, "print nothing but errors");
  // An error on one rank of several ends the job (MPI_Abort); committed units stay for a resume.
  auto fail = [&](const char* what, int code = svx::exit_code::kError) {
    const char* kind = code == svx::exit_code::kInternal ? "internal error" : "error";
    if (mpi->size() > 1) {
      std::fprintf(stderr, "svx-build: rank %d: %s: %s\n", mpi->rank(), kind, what);
      std::fflush(stderr);
      mpi->abort(code);
    }
    std::fprintf(stderr, "svx-build: %s: %s\n", kind, what);
    return code;
  };
  try {
    app.parse(argc, argv);
    svx::MpiTransport transport(*mpi);
    return run(o, transport);
  } catch (const svx::BuildRefused& e) {  // every rank has it: no MPI_Abort, rank 0 says why
    if (mpi->rank() == 0) std::fprintf(stderr, "svx-build: error: %s\n", e.what());
    return svx::exit_code::kError;
  } catch (const CLI::ParseError& e) {
    return mpi->rank() == 0
               ? app.exit(e)
               : (e.get_exit_code() == 0 ? svx::exit_code::kOk : svx::exit_code::kUsageOtherRank);
  } catch (const svx::Error& e) {
    return fail(e.what());
  } catch (const std::filesystem::filesystem_error& e) {
    return fail(e.what());
  } catch (const std::bad_alloc&) {
    return fail(
        "out of memory (std::bad_alloc): the volume or the plan needs more memory than "
        "this machine gives (try --memory-limit or more ranks)");
  } catch (const std::exception& e) {
    return fail(e.what(), svx::exit_code::kInternal);
  }
}
