#pragma once
#include <CLI/CLI.hpp>

namespace vdwgran {
// `vdwgran export`: a trajectory as extended XYZ or LAMMPS dump (export/export.hpp).
void add_export_command(CLI::App& app);
}  // namespace vdwgran
