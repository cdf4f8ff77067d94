// CLI plumbing shared by every subcommand (llama.cpp-style common options):
// each module registers its subcommands on the one `dmoe` binary; logs go to
// stderr, machine-readable JSON to stdout, errors map to sysexits codes.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace dmoe::cli {

using Json = nlohmann::ordered_json;

// A module's hook: adds its subcommands (with callbacks) to the root app.
using Registrar = std::function<void(CLI::App& root)>;

// Parses argv, runs the chosen subcommand, maps exceptions to exit codes:
//   dmoe::Error -> its code, CLI11 parse errors -> 64, anything else -> 70.
int run_main(int argc, char** argv, const std::vector<Registrar>& modules);

// Prints `j` to stdout as one JSON document (pretty when stdout is a TTY or
// `pretty` is set, compact otherwise), followed by a newline.
void print_json(const Json& j, bool pretty = true);

// Appends an "Examples:" block to a subcommand's --help.
void add_examples(CLI::App& app, const std::vector<std::string>& examples);

}  // namespace dmoe::cli
