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
  const dmoe::app::Invocation inv = dmoe::app::find_subcommand(argc, argv);
  if (inv.index > 0 && !dmoe::app::is_builtin(builtins, argv[inv.index]))
    return dmoe::app::run_external(argc, argv, inv, {DMOE_EXTERNAL_SUBCOMMANDS});
  std::vector<dmoe::cli::Registrar> modules = builtins;
  modules.push_back(dmoe::app::list_external_subcommands);
  return dmoe::cli::run_main(argc, argv, modules);
}
