#include "merge/build_driver.h"

#include <sys/resource.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cstring>

#include "core/error.h"
#include "io/process_io.h"
#include "io/raw_reader.h"
#include "merge/database_metadata.h"
#include "pipeline/build_lock.h"
#include "pipeline/cpu_set.h"
#include "pipeline/output_guard.h"

namespace svx {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

double peak_rss_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;  // Linux reports KiB
}

// Every file under `root` and their bytes.
std::pair<uint64_t, uint64_t> tree_size(const fs::path& root) {
  uint64_t files = 0, bytes = 0;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(root, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (it->is_regular_file(ec)) {
      ++files;
      bytes += it->file_size(ec);
    }
  }
  return {files, bytes};
}

// What a rank offers the assembly: its thread count (the CPUs it may use when none was set) and
// its CPU mask.
std::string assembly_offer(int threads) {
  const CpuSet mine = CpuSet::of_this_thread();
  const int32_t n = threads > 0 ? threads : std::max(1, mine.count());
  std::string offer(sizeof n, '\0');
  std::memcpy(offer.data(), &n, sizeof n);
  return offer + mine.bytes();
}

// The assembly's CPUs from the offers of the ranks on the root's node: the union of their masks,
// as many threads as they had together (at most one a CPU).
std::pair<CpuSet, int> assembly_cpus(const std::vector<std::string>& offers) {
  CpuSet cpus = CpuSet::of_this_thread();
  int threads = 0;
  for (const std::string& o : offers) {
    if (o.size() < sizeof(int32_t)) throw FormatError("internal: a short assembly offer");
    int32_t n = 0;
    std::memcpy(&n, o.data(), sizeof n);
    threads += n;
    cpus.unite(CpuSet::from_bytes(o.substr(sizeof n)));
  }
  return {cpus, std::clamp(threads, 1, std::max(1, cpus.count()))};
}

}  // namespace

BuildReport run_build(const VolumeReader& reader, const BuildConfig& config, const BuildRun& run,
                      Transport& transport, DatabaseWriter* external) {
  const auto start = Clock::now();
  const bool root = transport.root();
  config.validate();
  // The rank's thread count, for everything but the assembly (below).
  std::optional<tbb::global_control> rank_threads;
  if (run.threads > 0)
    rank_threads.emplace(tbb::global_control::max_allowed_parallelism, std::size_t(run.threads));
  const VolumeInfo& info = reader.info();
  const DatabaseHeader header = make_database_header(info, config);
  const BuildPlan plan(make_plan_inputs(info, config, run.memory_limit));
  WorkDirectory work(run.work_root.empty() ? fs::path(run.output.string() + ".work")
                                           : run.work_root);
  const BuildContext context{
      plan, config, header,
      ValueMapping::for_kind(info.type, config.value_kind, config.f32_range, config.f32_bits)};
  const int leaf = plan.layout().leaf_depth();

  // The root checks the output and the checkpoints; every rank learns the verdict.
  std::string problem;
  std::size_t found_units = 0;
  std::optional<BuildLock> lock;  // the root holds it until the database is committed
  std::vector<std::string> notes = info.warnings;
  if (root) {
    try {
      if (external == nullptr) {
        // Never an input (or its data file, its sidecar) as the output or its work files.
        std::vector<std::string> inputs{info.path};
        inputs.insert(inputs.end(), info.data_files.begin(), info.data_files.end());
        if (info.format == "raw") inputs.push_back(raw_sidecar_path(info.path));
        check_output_path(run.output, inputs);
        if (run.output.has_parent_path()) fs::create_directories(run.output.parent_path());
        lock.emplace(build_output_paths(run.output)[2]);
        if (!lock->replaced_stale_holder().empty()) {
          notes.push_back(lock->path().string() +
                          ": took over the stale lock of a build that is gone (" +
                          lock->replaced_stale_holder() + ")");
        }
        if (work.remove_if_finished(run.output)) {
          notes.push_back(work.root().string() +
                          ": removed the leftovers of the build that wrote " + run.output.string());
        }
        if (!run.overwrite && fs::exists(run.output)) {
          throw IoError(
              describe(run.output.string(), "database already exists (--overwrite to replace it)"));
        }
      }
      reader.verify();  // compressed input: every check value, once per build, before any work
      found_units = work.prepare(build_fingerprint(run.input, info, config, plan), run.restart,
                                 run.overwrite, &notes);
      if (run.merge_only) {
        for (const WorkUnit& u : plan.units(leaf)) {
          if (!work.has_unit(u)) {
            throw InputError(describe(work.root().string(),
                                      "leaf unit missing: " + to_string(u) +
                                          ": run the build (or resume it) before --merge-only"));
          }
        }
      }
    } catch (const std::exception& e) {
      problem = e.what();
    }
    if (run.on_warning) {
      for (const std::string& n : notes) run.on_warning(n);
    }
  }
  problem = transport.broadcast(problem);
  if (!problem.empty()) throw BuildRefused(problem);
  if (!root) work.attach(transport.rank());  // the root's prepare wrote the index
  if (root && run.on_start) run.on_start(plan, found_units);

  // Progress: the root counts its own units and drains what the others report.
  const uint64_t total = plan.total_work();
  uint64_t done = 0, resumed = 0;
  auto absorb = [&] {
    const auto [other_done, other_resumed] = transport.drain_progress();
    done += other_done;
    resumed += other_resumed;
    if (run.progress) run.progress(done, resumed, total);
  };
  const UnitCallback on_unit = [&](const WorkUnit& unit, bool skipped) {
    const uint64_t w = plan.unit_work(unit);
    if (root) {
      done += w;
      resumed += skipped ? w : 0;
      absorb();
    } else {
      transport.report_progress(w, skipped ? w : 0);
    }
    if (!skipped) transport.announce_commit();  // a rank waiting for it reads this rank's segment
    if (run.after_unit) run.after_unit(unit, skipped);
  };
  const auto poll = [&] {
    if (root) absorb();
  };

  // The levels, from the leaves up, one barrier after the last: a rank out of units of one level
  // starts on the next, whose units wait for the children other ranks are still building.
  const auto levels_start = Clock::now();
  RankWork mine;
  uint64_t read_bytes = 0, storage_bytes = 0;
  // An inner unit's wait for children: notices in slices of 50 ms (the root's progress drained,
  // a failed rank noticed between them), the whole directory read after a second without one.
  const CommitWait wait = [&](bool first) {
    for (int slice = 0; slice < 20; ++slice) {
      std::vector<int> ranks =
          transport.wait_for_commits(first && slice == 0, std::chrono::milliseconds(50));
      poll();
      transport.check_peers();
      if (!ranks.empty()) return ranks;
    }
    return std::vector<int>();
  };
  bool below_in_this_run = false;  // the level below was built by this run (maybe still is)
  for (int depth = leaf; depth >= 0; --depth) {
    if (run.merge_only && depth == leaf) continue;
    if (run.leaves_only && depth < leaf) break;
    // The rank's reads and those of its reader's worker process (HDF5, DICOM), whose reads of
    // the file would otherwise not count.
    ProcessIo before = self_process_io();
    before += reader.worker_io();
    build_level(reader, context, work, depth, transport.size(), on_unit, mine,
                below_in_this_run ? wait : CommitWait());
    below_in_this_run = true;
    if (depth == leaf) {
      ProcessIo after = self_process_io();
      after += reader.worker_io();
      read_bytes = after.rchar - before.rchar;
      storage_bytes = after.read_bytes - before.read_bytes;
    }
  }
  transport.barrier(poll);
  transport.settle_commits();
  const double level_seconds = since(levels_start);

  // Every rank's share, on the root.
  const std::vector<double> busy = transport.gather(mine.busy_seconds);
  const std::vector<double> waited = transport.gather(mine.wait_seconds);
  const std::vector<double> rss = transport.gather(peak_rss_mib());
  const std::vector<double> built = transport.gather(double(mine.units_built));
  const std::vector<double> skipped = transport.gather(double(mine.units_skipped));
  const std::vector<double> read = transport.gather(double(read_bytes));
  const std::vector<double> storage = transport.gather(double(storage_bytes));
  const std::vector<double> own = transport.gather(double(mine.own_input_bytes));
  const std::vector<double> directory_refreshes =
      transport.gather(double(mine.directory_refreshes));
  const std::vector<double> segment_refreshes = transport.gather(double(mine.segment_refreshes));
  const std::vector<std::string> offers =
      transport.gather_on_root_node(assembly_offer(run.threads));

  BuildReport report;
  report.layout = plan.layout();
  report.header = header;
  report.voxels = uint64_t(info.dims.product());
  report.input_bytes = report.voxels * voxel_type_size(info.type);
  if (!root) return report;
  report.resumed_units_found = found_units;
  report.level_seconds = level_seconds;
  for (std::size_t r = 0; r < busy.size(); ++r) {
    report.ranks.push_back({busy[r], waited[r], rss[r], uint64_t(built[r]), uint64_t(skipped[r]),
                            uint64_t(read[r]), uint64_t(storage[r]), uint64_t(own[r]),
                            uint64_t(directory_refreshes[r]), uint64_t(segment_refreshes[r])});
  }
  std::tie(report.work_files, report.work_bytes) = tree_size(work.root());
  if (run.leaves_only) return report;

  // The assembly: every unit's records, in key order, into the one database. Only the root
  // works now, so it runs on the CPUs and as many threads as every rank on its node had (its
  // records are the same for any count).
  const auto assembly_start = Clock::now();
  std::optional<DatabaseWriter> own_database;
  if (external == nullptr) own_database.emplace(run.output, header, run.overwrite);
  DatabaseWriter& database = external ? *external : *own_database;
  const auto [node_cpus, assembly_threads] = assembly_cpus(offers);
  rank_threads.reset();
  AssemblyReport assembled;
  {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                    std::size_t(assembly_threads));
    tbb::task_arena arena(assembly_threads);
    const CpuSetScope on_node(arena, node_cpus);
    arena.execute([&] { assembled = assemble_database(context, work, database); });
  }
  report.assembly_threads = assembly_threads;
  report.levels = std::move(assembled.levels);
  report.histogram = std::move(assembled.histogram);
  report.label_counts = std::move(assembled.label_counts);
  if (own_database) {
    own_database->put_metadata(make_database_metadata(config, report, run.input));
    own_database->commit();
    report.output_bytes = fs::file_size(run.output);
  }
  report.assembly_seconds = since(assembly_start);
  report.ranks[0].peak_rss_mib = peak_rss_mib();  // the root also assembled
  if (!run.keep_work) work.remove();
  report.seconds = since(start);
  return report;
}

}  // namespace svx
