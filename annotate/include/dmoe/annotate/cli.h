// The annotate module's subcommands: `dmoe annotate DATA_ROOT --out LABELS ...`
// and `dmoe annotate merge LABELS`.
#pragma once

#include <CLI/CLI.hpp>

namespace dmoe::annotate {
void register_cli(CLI::App& root);
}  // namespace dmoe::annotate
