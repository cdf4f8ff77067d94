// The synth module's subcommand: `dmoe synth`.
#pragma once

#include <CLI/CLI.hpp>

namespace dmoe::synth {
void register_cli(CLI::App& root);
}  // namespace dmoe::synth
