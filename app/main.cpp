// The one `dmoe` binary. Each module contributes its subcommands; the
// allocator (jemalloc with huge pages) is set in allocator.cpp.
#include "dmoe/annotate/cli.h"
#include "dmoe/audit/cli.h"
#include "dmoe/core/cli.h"
#include "dmoe/dataset/cli.h"
#include "dmoe/eval/cli.h"
#include "dmoe/shards/cli.h"
#include "dmoe/synth/cli.h"

int main(int argc, char** argv) {
  return dmoe::cli::run_main(
      argc, argv,
      {dmoe::dataset::register_cli, dmoe::synth::register_cli, dmoe::annotate::register_cli,
       dmoe::shards::register_cli, dmoe::eval::register_cli, dmoe::audit::register_cli});
}
