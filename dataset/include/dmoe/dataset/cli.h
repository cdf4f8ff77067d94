// The dataset module's subcommands: `dmoe inspect` (and later `dmoe dataset ...`).
#pragma once

#include <CLI/CLI.hpp>

namespace dmoe::dataset {
void register_cli(CLI::App& root);
}  // namespace dmoe::dataset
