// CLI plumbing shared by every subcommand (llama.cpp-style common options):
// each module registers its subcommands on the one `dmoe` binary; logs go to
// stderr, machine-readable JSON to stdout, errors map to sysexits codes.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "dmoe/core/ordered_json.h"

namespace dmoe::cli {

using Json = dmoe::Json;

// A module's hook: adds its subcommands (with callbacks) to the root app.
using Registrar = std::function<void(CLI::App& root)>;

// Parses argv, runs the chosen subcommand, maps exceptions to exit codes:
//   dmoe::Error -> its code, CLI11 parse errors -> 64, anything else -> 70.
int run_main(int argc, char** argv, const std::vector<Registrar>& modules);

// Prints `j` to stdout as one JSON document (dump_json: pretty or compact),
// followed by a newline.
void print_json(const Json& j, bool pretty = true);

// Appends an "Examples:" block to a subcommand's --help.
void add_examples(CLI::App& app, const std::vector<std::string>& examples);

// The options every long-running subcommand shares, spelled the same way
// everywhere:
//   --progress[=auto|always|never]  (bare --progress = always), --no-progress
//   --workers,-j N                  worker threads, 0 = all cores (resolve_workers, core/parallel.h)
//   --num-shards N --shard-index I  a job array's part; defaults from SLURM
struct CommonOptions {
  int progress = -1;  // ProgressMode: -1 auto, 0 never, 1 always
  int workers = 0;
  int num_shards = -1;   // -1: from $SLURM_ARRAY_TASK_COUNT, else 1
  int shard_index = -1;  // -1: from $SLURM_ARRAY_TASK_ID - $SLURM_ARRAY_TASK_MIN, else 0
};
void add_progress_options(CLI::App& app, CommonOptions& o);
void add_workers_option(CLI::App& app, CommonOptions& o, const std::string& what = "parallel workers");
void add_job_shard_options(CLI::App& app, CommonOptions& o, const std::string& unit = "clips");
// num_shards / shard_index with the SLURM defaults applied (no range check:
// the library validates them and names the option).
CommonOptions resolve_job_shard(CommonOptions o);
// "WIDTHxHEIGHT" (e.g. 400x225) -> {width, height}; a usage error (64) naming
// `option` otherwise.
std::pair<int, int> parse_resolution(const std::string& text, const std::string& option);

}  // namespace dmoe::cli
