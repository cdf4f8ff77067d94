// `dmoe eval-open-loop` (the executable dmoe-eval-open-loop, which `dmoe
// eval-open-loop ...` runs: app/dispatch.h; it loads LibTorch).
#pragma once

#include <CLI/CLI.hpp>

namespace dmoe::eval_model {
void register_cli(CLI::App& root);
}  // namespace dmoe::eval_model
