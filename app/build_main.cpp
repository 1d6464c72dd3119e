// `svx-build`: volume → split-voxel octree database, on any number of MPI ranks (or none: it
// also runs without mpirun). Each rank builds its z-slab's work units (pipeline/level_builds.h),
// exchanging overlap halos with its neighbours; rank 0 then builds the top levels, assembles the
// database and commits it atomically. Every unit is checkpointed in "<output>.work/": rerunning
// the same command after a crash resumes. A TOML job file (--config) gives defaults; flags
// override it.

#include <fmt/format.h>
#include <malloc.h>
#include <sys/resource.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/error.h"
#include "io/database_writer.h"
#include "io/raw_reader.h"
#include "io/volume_reader.h"
#include "app/progress_bar.h"
#include "merge/database_metadata.h"
#include "pipeline/build_job.h"
#include "pipeline/build_lock.h"
#include "pipeline/output_guard.h"
#include "pipeline/mpi_session.h"
#include "merge/merge_levels.h"
#include "merge/octree_builder.h"

namespace {

struct Overrides {
  std::string config, input, output, kind, solver, type, byte_order, dataset, summary_json;
  std::string reconstruction, memory_limit;
  std::optional<int> block_width, overlap, inner_overlap, brick_size, iterations, threads, f32_bits;
  std::optional<double> threshold, min_barycentre_distance;
  std::optional<uint64_t> header_bytes;
  std::vector<int64_t> dims;
  std::vector<float> f32_range;
  bool overwrite = false, quiet = false, restart = false, merge_only = false, keep_work = false;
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
  const double scale = unit.empty() ? 1.0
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
  if (!o.kind.empty()) {
    const auto kind = svx::parse_value_kind(o.kind);
    if (!kind) throw svx::InputError("--kind " + o.kind + ": expected label or intensity");
    c.value_kind = *kind;
  }
  if (!o.reconstruction.empty()) {
    if (o.reconstruction == "split") {
      c.reconstruction = svx::Reconstruction::kSplit;
    } else if (o.reconstruction == "nearest") {
      c.reconstruction = svx::Reconstruction::kNearest;
    } else if (o.reconstruction == "linear") {
      c.reconstruction = svx::Reconstruction::kLinear;
    } else {
      throw svx::InputError("--reconstruction " + o.reconstruction + ": expected split, nearest or linear");
    }
  }
  if (!o.solver.empty()) {
    if (o.solver != "lloyd" && o.solver != "exact") {
      throw svx::InputError("--solver " + o.solver + ": expected lloyd or exact");
    }
    c.split.solver = o.solver == "exact" ? svx::TwoMeansSolver::kExact : svx::TwoMeansSolver::kLloyd;
  }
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

double peak_rss_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;  // Linux reports KiB
}

nlohmann::json summary_json(const svx::BuildReport& r, const std::filesystem::path& output, int ranks,
                            const std::vector<double>& rank_rss_mib, uint64_t memory_limit,
                            uint64_t units_built, uint64_t units_resumed) {
  uint64_t cells = 0, split = 0, bricks = 0;
  for (const auto& l : r.levels) {
    cells += l.cells;
    split += l.split_cells;
    bricks += l.stored_bricks;
  }
  const auto& leaf = r.levels.back();
  return {{"output", output.string()},
          {"ranks", ranks},
          {"seconds", r.seconds},
          {"voxels", r.voxels},
          {"mvoxels_per_second", double(r.voxels) / r.seconds / 1e6},
          {"input_bytes", r.input_bytes},
          {"output_bytes", std::filesystem::file_size(output)},
          {"depth_count", r.levels.size()},
          {"stored_bricks", bricks},
          {"leaf_split_fraction", leaf.cells ? double(leaf.split_cells) / double(leaf.cells) : 0.0},
          {"split_fraction", cells ? double(split) / double(cells) : 0.0},
          {"memory_limit_mib", double(memory_limit) / 1048576.0},
          {"peak_rss_mib", rank_rss_mib},
          {"units_built", units_built},
          {"units_resumed", units_resumed}};
}

// Fault injection for the checkpoint tests: SIGKILL this process after it committed N units.
uint64_t kill_after_units() {
  const char* v = std::getenv("SVX_TEST_KILL_AFTER_UNITS");
  return v ? std::strtoull(v, nullptr, 10) : 0;
}

int run(const Overrides& o, const svx::MpiSession& mpi) {
  const auto start = std::chrono::steady_clock::now();
  const bool root = mpi.rank() == 0;
  const svx::BuildJob job = make_job(o);
  std::optional<tbb::global_control> threads;
  if (o.threads) threads.emplace(tbb::global_control::max_allowed_parallelism, std::size_t(*o.threads));
  const std::string& limit_text = o.memory_limit.empty() ? job.memory_limit : o.memory_limit;
  const uint64_t memory_limit = limit_text.empty() ? 0 : parse_bytes(limit_text);

  const auto reader = svx::open_volume(job.input, job.open_options);
  const svx::VolumeInfo& info = reader->info();
  const svx::DatabaseHeader header = svx::make_database_header(info, job.config);
  const svx::BuildPlan plan(svx::make_plan_inputs(info, job.config, mpi.size(), memory_limit));
  const svx::WorkDirectory work(job.output.string() + ".work");
  const svx::BuildContext context{plan, job.config, header,
                                  svx::ValueMapping::for_type(info.type, job.config.f32_range, job.config.f32_bits)};

  // Rank 0 checks the output and the checkpoints; everyone learns the verdict.
  std::string problem;
  std::size_t found_units = 0;
  std::optional<svx::BuildLock> lock;  // rank 0 holds it until the database is committed
  std::vector<std::string> notes = info.warnings;
  if (root) {
    try {
      std::vector<std::string> inputs{info.path};
      inputs.insert(inputs.end(), info.data_files.begin(), info.data_files.end());
      if (info.format == "raw") inputs.push_back(svx::raw_sidecar_path(info.path));
      svx::check_output_path(job.output, inputs);
      if (job.output.has_parent_path()) std::filesystem::create_directories(job.output.parent_path());
      lock.emplace(svx::build_output_paths(job.output)[2]);
      if (!lock->replaced_stale_holder().empty()) {
        notes.push_back(lock->path().string() + ": took over the stale lock of a build that is gone (" +
                        lock->replaced_stale_holder() + ")");
      }
      if (work.remove_if_finished(job.output)) {
        notes.push_back(work.root().string() + ": removed the leftovers of the build that wrote " +
                        job.output.string());
      }
      if (!o.overwrite && std::filesystem::exists(job.output)) {
        throw svx::IoError(svx::describe(job.output.string(), "database already exists (--overwrite to replace it)"));
      }
      reader->verify();  // compressed input: every check value, once per build, before any work
      found_units = work.prepare(svx::build_fingerprint(job.input, info, job.config, plan), o.restart,
                                 o.overwrite, &notes);
    } catch (const std::exception& e) {
      problem = e.what();
    }
    if (!o.quiet) {
      for (const std::string& n : notes) std::fprintf(stderr, "svx-build: warning: %s\n", n.c_str());
    }
  }
  problem = mpi.broadcast(problem);
  if (!problem.empty()) {
    if (root) throw svx::InputError(problem);
    return 1;
  }
  if (root && !o.quiet) {
    std::fprintf(stderr, "svx-build: %s: %s %lld×%lld×%lld %s on %d rank%s, slab depth %d, %lld-node units%s\n",
                 job.input.c_str(), info.format.c_str(), (long long)info.dims.x, (long long)info.dims.y,
                 (long long)info.dims.z, std::string(svx::voxel_type_name(info.type)).c_str(), mpi.size(),
                 mpi.size() == 1 ? "" : "s", plan.slab_depth(), (long long)plan.tile_width(),
                 found_units ? fmt::format(", resuming: {} units already committed", found_units).c_str() : "");
  }

  svx::ProgressChannel channel(mpi);
  svx::app::ProgressBar bar(plan.total_work(), root && !o.quiet, isatty(STDERR_FILENO) != 0);
  uint64_t done = 0, resumed = 0, built_units = 0, resumed_units = 0;
  const uint64_t kill_after = kill_after_units();
  auto absorb = [&] {  // work reported by the other ranks
    const auto [other_done, other_resumed] = channel.drain();
    done += other_done;
    resumed += other_resumed;
  };
  const svx::UnitCallback on_unit = [&](const svx::WorkUnit& unit, bool skipped) {
    const uint64_t w = plan.unit_work(unit);
    (skipped ? resumed_units : built_units) += 1;
    if (!skipped && kill_after && built_units == kill_after) std::raise(SIGKILL);
    if (root) {
      done += w;
      resumed += skipped ? w : 0;
      absorb();
      bar.update(done, resumed);
    } else {
      channel.report(w, skipped ? w : 0);
    }
  };

  using Clock = std::chrono::steady_clock;
  auto since = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
  const auto rank_start = Clock::now();
  svx::MpiHaloExchange exchange(mpi);
  if (!o.merge_only) {
    svx::build_rank_levels(*reader, context, work, mpi.rank(), &exchange, on_unit);
  } else if (root) {
    for (const svx::WorkUnit& u : plan.merge_units(plan.layout().leaf_depth())) {
      if (!work.has_unit(u)) {
        throw svx::InputError(svx::describe(work.unit_path(u).string(),
                                            "leaf unit missing: run the build (or resume it) before --merge-only"));
      }
    }
  }
  const double rank_seconds = since(rank_start);  // this rank's own work, before waiting
  const auto barrier = [&] {
    mpi.barrier([&] {
      if (root) {
        absorb();
        bar.update(done, resumed);
      }
    });
  };
  barrier();
  const double rank_phase_seconds = since(rank_start);
  // The levels above the slabs, shared out over the ranks (merge/merge_levels.h).
  const auto merge_start = Clock::now();
  if (!o.merge_only) svx::build_merge_levels(context, work, on_unit, mpi.rank(), barrier);
  const std::vector<double> rank_busy = mpi.gather(rank_seconds);
  const std::vector<double> rank_rss = mpi.gather(peak_rss_mib());
  // The job's unit counts: every rank's, not only rank 0's.
  const std::vector<double> rank_built = mpi.gather(double(built_units));
  const std::vector<double> rank_resumed = mpi.gather(double(resumed_units));
  if (!root) return 0;
  built_units = 0;
  resumed_units = 0;
  for (double b : rank_built) built_units += uint64_t(b);
  for (double r : rank_resumed) resumed_units += uint64_t(r);

  if (o.merge_only) {
    // Rebuilds nothing that is committed; builds the inner units a partial run left out.
    svx::build_rank_levels(*reader, context, work, 0, nullptr, on_unit);
    svx::build_merge_levels(context, work, on_unit);
  }
  bar.finish();
  const double merge_seconds = since(merge_start);
  const auto assembly_start = Clock::now();
  svx::DatabaseWriter database(job.output, header, o.overwrite);
  svx::AssemblyReport assembled = svx::assemble_database(context, work, database);
  svx::BuildReport report;
  report.layout = plan.layout();
  report.header = header;
  report.levels = std::move(assembled.levels);
  report.histogram = std::move(assembled.histogram);
  report.voxels = uint64_t(info.dims.product());
  report.input_bytes = report.voxels * svx::voxel_type_size(info.type);
  database.put_metadata(svx::make_database_metadata(job.config, report, job.input));
  database.commit();
  const double assembly_seconds = since(assembly_start);
  if (!o.keep_work) work.remove();
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  std::vector<double> rss = rank_rss;
  rss[0] = peak_rss_mib();  // rank 0 also merged
  nlohmann::json summary =
      summary_json(report, job.output, mpi.size(), rss, memory_limit, built_units, resumed_units);
  summary["phase_seconds"] = {{"rank_phase", rank_phase_seconds},
                              {"rank_busy", rank_busy},
                              {"merge_levels", merge_seconds},
                              {"assembly", assembly_seconds}};
  if (!o.quiet) {
    std::printf("svx-build: wrote %s: %zu levels, %llu bricks, %.1f%% split voxels at the leaves, "
                "%.2f MB in, %.2f MB out, %.2f s, %.1f Mvoxel/s, peak RSS %.0f MiB (rank 0)\n",
                job.output.c_str(), report.levels.size(),
                (unsigned long long)summary["stored_bricks"].get<uint64_t>(),
                100.0 * summary["leaf_split_fraction"].get<double>(), double(report.input_bytes) / 1e6,
                double(summary["output_bytes"].get<uint64_t>()) / 1e6, report.seconds,
                summary["mvoxels_per_second"].get<double>(), rss[0]);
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
    return 1;
  }
  CLI::App app{"svx-build: build a split-voxel octree database from a volume"};
  Overrides o;
  app.add_option("input", o.input, "input volume (raw, NRRD, NIfTI, MetaImage, HDF5 file.h5:/dataset)");
  app.add_option("-c,--config", o.config, "TOML build job (configs/*.toml); flags override it")
      ->check(CLI::ExistingFile);
  app.add_option("-o,--output", o.output, "output database (.svxdb)");
  app.add_option("--kind", o.kind, "label | intensity");
  app.add_option("--block-width", o.block_width, "N: voxels per split-voxel edge (2 or 4)");
  app.add_option("--overlap", o.overlap, "M: overlap layers of the leaves (0..2)");
  app.add_option("--inner-overlap", o.inner_overlap, "M of the inner levels (0..2)");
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
  app.add_option("--reconstruction", o.reconstruction, "split (default) | nearest | linear (baseline pyramids)");
  app.add_option("--memory-limit", o.memory_limit, "per-rank budget for work-unit buffers, e.g. 512M, 2G");
  app.add_flag("--restart", o.restart, "discard the checkpoints of a different earlier build");
  app.add_flag("--merge-only", o.merge_only, "only the merge: top levels and the database from committed units");
  app.add_flag("--keep-work", o.keep_work, "keep <output>.work/ after the database is committed");
  app.add_flag("--overwrite", o.overwrite, "replace an existing output database");
  app.add_flag("-q,--quiet", o.quiet, "print nothing but errors");
  // An error on one rank of several ends the job (MPI_Abort); committed units stay for a resume.
  auto fail = [&](const char* what) {
    if (mpi->size() > 1) {
      std::fprintf(stderr, "svx-build: rank %d: error: %s\n", mpi->rank(), what);
      std::fflush(stderr);
      mpi->abort(1);
    }
    std::fprintf(stderr, "svx-build: error: %s\n", what);
    return 1;
  };
  try {
    app.parse(argc, argv);
    return run(o, *mpi);
  } catch (const CLI::ParseError& e) {
    return mpi->rank() == 0 ? app.exit(e) : (e.get_exit_code() == 0 ? 0 : 2);
  } catch (const svx::Error& e) {
    return fail(e.what());
  } catch (const std::filesystem::filesystem_error& e) {
    return fail(e.what());
  } catch (const std::bad_alloc&) {
    return fail("out of memory (std::bad_alloc): the volume or the plan needs more memory than "
                "this machine gives (try --memory-limit or more ranks)");
  } catch (const std::exception& e) {
    return fail(e.what());
  }
}
