#pragma once
#include <CLI/CLI.hpp>

namespace vdwgran {
// `vdwgran info SCENE.toml [--set KEY=VALUE]... [--json]`
void add_info_command(CLI::App& app);
}  // namespace vdwgran
