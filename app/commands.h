#pragma once
// Each `svx` subcommand lives in its own file and registers itself on the CLI11 app.

#include <CLI/CLI.hpp>

namespace svx::app {

void register_synth_command(CLI::App& app);
void register_info_command(CLI::App& app);
void register_diff_command(CLI::App& app);

}  // namespace svx::app
