// The `dmoe` binary: the subcommands that start without OpenCV (inspect,
// annotate, eval) are built in; any other runs the executable dmoe-NAME next
// to it (dispatch.h), e.g. dmoe-synth, dmoe-dataset and dmoe-audit
// (subcommand_main.cpp). The allocator (jemalloc with huge pages) is set in
// allocator.cpp, linked into all of them.
#include "dispatch.h"
#include "dmoe/annotate/cli.h"
#include "dmoe/dataset/cli.h"
#include "dmoe/eval/cli.h"

int main(int argc, char** argv) {
  const std::vector<dmoe::cli::Registrar> builtins = {dmoe::dataset::register_cli,
                                                      dmoe::annotate::register_cli, dmoe::eval::register_cli};
  // The model evaluators (LibTorch) under `dmoe eval` (dmoe-eval-open-loop, dmoe-eval-closed-loop).
  const std::vector<dmoe::app::NestedCommand> nested = {{"eval", "open-loop"}, {"eval", "closed-loop"}};
  const dmoe::app::Invocation inv =
      dmoe::app::resolve_nested(argc, argv, dmoe::app::find_subcommand(argc, argv), nested);
  if (inv.index > 0 && (!inv.name.empty() || !dmoe::app::is_builtin(builtins, argv[inv.index]))) {
    std::vector<std::string> known = {DMOE_EXTERNAL_SUBCOMMANDS};
    for (const auto& n : nested) known.push_back(n.parent + "-" + n.child);
    return dmoe::app::run_external(argc, argv, inv, known);
  }
  std::vector<dmoe::cli::Registrar> modules = builtins;
  modules.push_back(dmoe::app::list_external_subcommands);
  return dmoe::cli::run_main(argc, argv, modules);
}
