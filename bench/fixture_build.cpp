// svx_fixture_build: the single-process build (pipeline/octree_builder.h, the library entry point
// that svx-build's one-rank run also goes through) without MPI, for benchmark machines that
// have a GPU but no MPI runtime (bench/render_gpu.sh). Not a user tool: users run svx-build.
//
//   svx_fixture_build INPUT -o OUT.svxdb [--kind label|intensity] [--reconstruction split|nearest|linear]

#include <tbb/global_control.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "core/error.h"
#include "io/database_writer.h"
#include "merge/database_metadata.h"
#include "merge/octree_builder.h"

int main(int argc, char** argv) {
  CLI::App app{"single-process split-voxel build for benchmark fixtures"};
  std::string input, output, kind = "label", reconstruction = "split";
  int threads = 0;
  app.add_option("input", input)->required();
  app.add_option("-o,--output", output)->required();
  app.add_option("--kind", kind);
  app.add_option("--reconstruction", reconstruction);
  app.add_option("--threads", threads);
  CLI11_PARSE(app, argc, argv);
  try {
    std::optional<tbb::global_control> limit;
    if (threads > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    svx::BuildConfig config;
    config.value_kind = svx::parse_value_kind(kind).value_or(svx::ValueKind::kLabel);
    config.reconstruction = reconstruction == "linear"    ? svx::Reconstruction::kLinear
                            : reconstruction == "nearest" ? svx::Reconstruction::kNearest
                                                          : svx::Reconstruction::kSplit;
    const auto reader = svx::open_volume(input);
    svx::DatabaseWriter db(output, svx::make_database_header(reader->info(), config), true);
    const svx::BuildReport report = svx::build_octree(*reader, config, db, {}, output + ".work");
    db.put_metadata(svx::make_database_metadata(config, report, input));
    db.commit();
    std::filesystem::remove_all(output + ".work");
    std::printf("svx_fixture_build: %s: %.2f s, %.1f Mvoxel/s\n", output.c_str(), report.seconds,
                double(report.voxels) / report.seconds / 1e6);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "svx_fixture_build: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
