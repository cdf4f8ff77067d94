// The audit module's subcommand: `dmoe audit LABELS --data DATA_ROOT --out REPORT_DIR ...`.
#pragma once

#include <CLI/CLI.hpp>

namespace dmoe::audit {
void register_cli(CLI::App& root);
}  // namespace dmoe::audit
