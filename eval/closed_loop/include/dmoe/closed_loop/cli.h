// `dmoe eval-closed-loop AGENT --out DIR [--routes FILE | --preset P --seed N] ...` (issue 13).
#pragma once

#include <CLI/CLI.hpp>

namespace dmoe::closed_loop {
void register_cli(CLI::App& root);
}  // namespace dmoe::closed_loop
