// `svx`: the user-facing tool. Subcommands: synth (generate analytic scenes), info (describe a
// volume or a database); `svx build`, `svx render` and `svx view` run the programs svx-build
// (MPI), svx-render and svx-view installed beside it — separate programs, so that the renderer
// and the viewer never link MPI.

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "app/commands.h"
#include "core/error.h"
#include "core/exit_codes.h"

// Replaces this process with the sibling program for `svx build|render|view ARGS…`.
int run_sibling(const std::string& program, int argc, char** argv) {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::filesystem::path sibling =
      (ec ? std::filesystem::path(argv[0]) : self).parent_path() / program;
  std::vector<char*> args{const_cast<char*>(sibling.c_str())};
  for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  ::execv(sibling.c_str(), args.data());
  std::fprintf(stderr, "svx: error: cannot run %s: %s\n", sibling.c_str(), std::strerror(errno));
  return svx::exit_code::kError;
}

int main(int argc, char** argv) {
  if (argc >= 2) {
    const std::string command = argv[1];
    if (command == "build" || command == "render" || command == "view") {
      return run_sibling("svx-" + command, argc, argv);
    }
  }
  CLI::App app{
      "svx: split-voxel octrees for terabyte volumes\n"
      "  also: svx build … (svx-build), svx render … (svx-render), svx view … (svx-view)"};
  app.require_subcommand(1);
  svx::app::register_synth_command(app);
  svx::app::register_info_command(app);
  svx::app::register_diff_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const svx::Error& e) {
    std::fprintf(stderr, "svx: error: %s\n", e.what());
    return svx::exit_code::kError;
  } catch (const std::filesystem::filesystem_error& e) {
    std::fprintf(stderr, "svx: error: %s\n", e.what());
    return svx::exit_code::kError;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "svx: error: out of memory (std::bad_alloc)\n");
    return svx::exit_code::kError;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "svx: internal error: %s\n", e.what());
    return svx::exit_code::kInternal;
  }
  return svx::exit_code::kOk;
}
