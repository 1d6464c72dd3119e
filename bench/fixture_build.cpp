// svx_fixture_build: the single-process build (merge/build_driver.h, the driver svx-build also
// runs, here on the loopback transport) without MPI, for benchmark machines that
// have a GPU but no MPI runtime (bench/render_gpu.sh). Not a user tool: users run svx-build.
//
//   svx_fixture_build INPUT -o OUT.svxdb [--kind label|intensity] [--reconstruction
//   split|nearest|linear]
//                     [--construction error|threshold] [--threads N]
// --construction: intensities' split construction (core/split_construction.h): error (the
// default) or threshold (the paper's rule with dominant inner values), for bench/build_bench.sh.

#include <tbb/global_control.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "core/error.h"
#include "core/exit_codes.h"
#include "core/split_names.h"
#include "merge/build_driver.h"
#include "pipeline/build_input.h"
#include "pipeline/loopback_transport.h"

int main(int argc, char** argv) {
  CLI::App app{"single-process split-voxel build for benchmark fixtures"};
  std::string input, output, kind = "label", reconstruction = "split", construction = "error";
  int threads = 0;
  app.add_option("input", input)->required();
  app.add_option("-o,--output", output)->required();
  app.add_option("--kind", kind);
  app.add_option("--reconstruction", reconstruction);
  app.add_option("--threads", threads);
  app.add_option("--construction", construction,
                 "intensities: error, or threshold (the paper's rule at every level, dominant "
                 "inner resampling)");
  CLI11_PARSE(app, argc, argv);
  return svx::exit_code::run_guarded("svx_fixture_build", [&] {
    std::optional<tbb::global_control> limit;
    if (threads > 0)
      limit.emplace(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    svx::BuildConfig config;
    config.value_kind = svx::parse_value_kind(kind, "--kind");
    config.reconstruction = svx::parse_reconstruction(reconstruction, "--reconstruction");
    if (svx::parse_split_choice(construction, "--construction") == svx::SplitChoice::kThreshold) {
      config.split.choice = config.split.inner_choice = svx::SplitChoice::kThreshold;
      config.split.inner_resample = svx::InnerResample::kDominant;
    }
    const auto reader = svx::open_build_input(input);
    svx::BuildRun run;
    run.input = input;
    run.output = output;
    run.overwrite = true;
    run.restart = true;
    svx::LoopbackHub hub(1);
    svx::LoopbackTransport transport(hub, 0);
    const svx::BuildReport report = svx::run_build(*reader, config, run, transport);
    std::printf("svx_fixture_build: %s: %.2f s, %.1f Mvoxel/s\n", output.c_str(), report.seconds,
                double(report.voxels) / report.seconds / 1e6);
    return svx::exit_code::kOk;
  });
}
