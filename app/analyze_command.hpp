// The `vdwgran analyze` subcommand: structure analysis of an H5MD trajectory.
#pragma once
#include <CLI/CLI.hpp>

namespace vdwgran {

// Registers `analyze` on app; its callback runs the analysis when the subcommand is chosen
// (vdwgran::InputError for bad input, which the driver turns into exit status 2).
void add_analyze_command(CLI::App& app);

}  // namespace vdwgran
