// The shards module's subcommands: `dmoe dataset build|verify|merge`.
#pragma once

#include <CLI/CLI.hpp>

namespace dmoe::shards {
void register_cli(CLI::App& root);
}  // namespace dmoe::shards
