// Git-style subcommands: `dmoe NAME ARGS...` with a NAME that is not built
// into the `dmoe` binary runs the executable `dmoe-NAME` from the folder of
// the running `dmoe` (/proc/self/exe) with ARGS (execv: its exit code is
// dmoe's). The subcommands that need OpenCV (synth, dataset, audit) are such
// executables, so that `dmoe --version`, `inspect`, `annotate` and `eval`
// start without loading it; the trainer (`dmoe-train`, with LibTorch) is
// one too. A root option before NAME reaches the executable as an
// environment variable: --log-level L as DMOE_LOG_LEVEL=L.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "dmoe/core/cli.h"

namespace dmoe::app {

// Where NAME is in argv (0: no subcommand to dispatch: none given, a root
// option other than --log-level first, or a token that cannot name an
// executable), and the value of a --log-level before it.
struct Invocation {
  int index = 0;
  std::string log_level;
  std::string name;  // the executable's NAME when it is not argv[index] (nested names)
};
Invocation find_subcommand(int argc, char** argv);

// A two-word command that runs an executable: `dmoe eval open-loop ARGS...`
// runs dmoe-eval-open-loop ARGS... (the model evaluators load LibTorch, while
// `dmoe eval bench2drive` is built into dmoe).
struct NestedCommand {
  std::string parent, child;
};
// `inv` moved onto the second word, named PARENT-CHILD, when argv holds one of
// `nested` there; otherwise `inv` unchanged.
Invocation resolve_nested(int argc, char** argv, Invocation inv, const std::vector<NestedCommand>& nested);

// Whether one of `modules` registers a subcommand called `name`.
bool is_builtin(const std::vector<cli::Registrar>& modules, const std::string& name);

// The folder of the running executable.
std::filesystem::path self_dir();
// NAMEs of the executables dmoe-NAME in `dir`, sorted.
std::vector<std::string> external_subcommands(const std::filesystem::path& dir);
// A Registrar that lists them in the root --help.
void list_external_subcommands(CLI::App& root);

// Replaces the process by dmoe-NAME (argv[inv.index] names it) with the
// arguments after NAME. Returns only when that fails, with the exit code
// after printing why on stderr: EX_UNAVAILABLE (69) when NAME is one of
// `known` (a part of the toolkit that is not installed) or the file cannot be
// run, EX_USAGE (64) for an unknown NAME.
int run_external(int argc, char** argv, const Invocation& inv, const std::vector<std::string>& known);

// The main of dmoe-NAME: runs `module`'s subcommand NAME with this process's
// arguments, as `dmoe NAME ARGS...` would (same help, errors and exit codes).
int run_as_subcommand(const std::string& name, int argc, char** argv, const cli::Registrar& module);

// For the LibTorch executables: unless the user set OMP_WAIT_POLICY, re-executes
// this program with OMP_WAIT_POLICY=PASSIVE. libgomp reads it once, when it is
// loaded, and its default (threads spin after every parallel region) made the
// trainer's decode workers starve: 17 vs 380 samples/s for the tiny recipe on 2
// cores. Returns only when it did not re-execute.
void ensure_passive_openmp(char** argv);

}  // namespace dmoe::app
