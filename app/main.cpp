// `svx`: the user-facing tool. Subcommands: synth (generate analytic scenes), info (describe a
// volume or a database). The distributed build is `svx-build`, the renderer `svx-render`.

#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "app/commands.h"
#include "core/error.h"

int main(int argc, char** argv) {
  CLI::App app{"svx: split-voxel octrees for terabyte volumes"};
  app.require_subcommand(1);
  svx::app::register_synth_command(app);
  svx::app::register_info_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const svx::Error& e) {
    std::fprintf(stderr, "svx: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "svx: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}
