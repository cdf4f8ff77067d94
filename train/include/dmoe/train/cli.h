// The trainer's subcommand: `dmoe train` (the executable dmoe-train, which
// `dmoe train ...` runs: app/dispatch.h; only it loads LibTorch).
#pragma once

#include <CLI/CLI.hpp>

namespace dmoe::train {
void register_cli(CLI::App& root);
}  // namespace dmoe::train
