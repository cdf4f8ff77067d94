// The eval module's subcommands: `dmoe eval bench2drive` (issue 6).
#pragma once

#include <CLI/CLI.hpp>

namespace dmoe::eval {
void register_cli(CLI::App& root);
}  // namespace dmoe::eval
